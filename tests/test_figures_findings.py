"""The measured findings of docs/results.md (incline.figures.findings): the statistics it
quotes, checked on a summary whose answers are known."""
import math

import numpy as np
import pytest
import xarray as xr

from incline.figures import findings


def _summary():
    """Two preparations, three angles, three seeds; RL's last angle flows everywhere."""
    A = np.array([0.0, 10.0, 20.0])
    phi = np.array([[[0.80, 0.82, 0.84], [0.81, 0.83, 0.85], [0.82, 0.84, 0.86]],
                    [[0.80, 0.81, 0.82], [0.80, 0.81, 0.82], [0.0, 0.0, 0.0]]])
    code = np.ones((2, 3, 3), np.int8)
    code[1, 2] = 0
    Z = np.array([[4.0, 3.8, 3.6], [3.5, 3.5, np.nan]])
    ds = xr.Dataset(
        {"layer_phi_bulk": (("prep", "alpha", "seed"), phi),
         "layer_h": (("prep", "alpha", "seed"), np.full((2, 3, 3), 12.0)),
         "layer_outcome": (("prep", "alpha", "seed"), code),
         "n_static": (("prep", "alpha"), (code == 1).sum(-1)),
         "n_static_micro": (("prep", "alpha"), (code == 1).sum(-1)),
         "Z": (("prep", "alpha"), Z), "Z_std": (("prep", "alpha"), np.full((2, 3), 0.3)),
         "tau": (("prep", "alpha"), np.array([[90.0, 70.0, 60.0], [91.0, 89.0, np.nan]])),
         "tau_stderr": (("prep", "alpha"), np.full((2, 3), 2.0)),
         "alpha_c": ("prep", np.array([25.0, 16.0])),
         "alpha_c_width": ("prep", np.array([0.5, 1.0]))},
        coords={"prep": ["GG", "RL"], "alpha": A, "seed": [0, 1, 2]})
    ds.attrs["scale"] = "test"
    return ds


def test_layer_numbers_over_static_layers_only():
    ds = _summary()
    m, se, n = findings.layer_stat(ds, "phi_bulk", 1)  # RL: the flowing zeros left out
    x = np.array([0.80, 0.81, 0.82, 0.80, 0.81, 0.82])
    assert n == 6 and m == pytest.approx(x.mean(), abs=1e-15)
    assert se == pytest.approx(x.std(ddof=1) / math.sqrt(6), rel=1e-12)
    m, se, n = findings.layer_stat(ds, "phi_bulk", 0, 2)
    assert n == 3 and m == pytest.approx(0.84) and se == pytest.approx(0.02 / math.sqrt(3))


def test_micro_standard_error_over_layers():
    v, se = findings.micro_stat(_summary(), "Z", 0, 1)
    assert v == 3.8 and se == pytest.approx(0.3 / math.sqrt(3))


def test_slope_recovers_a_line_and_its_error():
    x = np.array([0.0, 10.0, 20.0, 30.0])
    s, e = findings.slope(x, 1 + 0.02 * x, np.full(4, 0.1))
    assert s == pytest.approx(0.02, rel=1e-12)
    # equal weights: se = sigma / sqrt(sum (x - mean x)^2)
    assert e == pytest.approx(0.1 / math.sqrt(((x - x.mean()) ** 2).sum()), rel=1e-12)
    y = 1 + 0.02 * x + np.array([0.1, -0.1, -0.1, 0.1])  # unweighted: residual variance
    s, e = findings.slope(x, y, np.full(4, np.nan))
    assert s == pytest.approx(0.02, abs=1e-12) and e > 0
    assert all(map(math.isnan, findings.slope(x[:2], x[:2], x[:2])))


def test_markdown_quotes_the_numbers():
    md = findings.findings_markdown(_summary())
    # GG: phi over its 9 static layers, Z falls by 0.2 per 10 deg exactly
    gg = _summary()["layer_phi_bulk"].values[0].ravel()
    se = gg.std(ddof=1) / 3
    assert f"| GG | 25 | 0.5 | 9 | {gg.mean():.3g} ± {se:.2g} |" in md
    # slope se per 10 deg: (0.3 / sqrt 3) / sqrt(sum (alpha - 10)^2 = 200) x 10
    se_slope = 10 * 0.3 / math.sqrt(3) / math.sqrt(200)
    assert f"| -0.2 ± {se_slope:.2g} |" in md.split("## Packing")[0]
    # RL's flowing angle has no row; its alpha / alpha_c uses its own alpha_c
    assert "| RL | 20 |" not in md and "| RL | 10 | 0.62 | 3 |" in md
    assert "| GG | 10 | 0.4 | 3 | 70 ± 2 |" in md
