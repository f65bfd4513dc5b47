"""Bootstrap uncertainties of the fit (incline.elastic.fit): per-load synthetic profiles
from the forward model, independent noise (the bootstrap must agree with the curvature of
chi^2, which is exact there) and layers that differ from one another (the bootstrap over
layers must see it; the curvature cannot); seeded reruns identical."""
import math

import numpy as np
import pytest
import xarray as xr

from incline.elastic.fit import COMPONENTS, SlabModel, fit_profiles

T61 = np.linspace(-3.0, 3.0, 61)
THETAS = (0.0, -60.0, 60.0)
MAT = dict(tau=30.0, R=0.8, T=0.6, nu21=0.2)


def _per_load(n_layers, loads_per_layer, *, load_noise, layer_tau_spread=0.0, seed):
    """Loads' profiles: the model of a layer (tau of each layer drawn around MAT's with
    standard deviation ``layer_tau_spread``, degrees) plus independent noise per point of
    ``load_noise`` times the sigma_nn peak."""
    model = SlabModel(THETAS, T61, 1.0)
    peak = np.abs(model.profiles(**MAT)[:, 0]).max()
    rng = np.random.default_rng(seed)
    sl, lay = [], []
    for k in range(n_layers):
        mat = dict(MAT, tau=MAT["tau"] + layer_tau_spread * rng.standard_normal())
        clean = model.profiles(**mat)
        for _ in range(loads_per_layer):
            sl.append(clean + load_noise * peak * rng.standard_normal(clean.shape))
            lay.append(k)
    sl = np.array(sl)
    dims = ("theta", "component", "t")
    return xr.Dataset(
        {"sigma": (dims, sl.mean(0)), "sigma_std": (dims, sl.std(0, ddof=1)),
         "sigma_load": (("load",) + dims, sl), "layer_of_load": (("load",), np.array(lay))},
        coords={"theta": list(THETAS), "component": list(COMPONENTS), "t": T61},
        attrs={"depth": 1.0, "n_loads": sl.shape[0], "h": 1.0, "n_layers": n_layers})


def test_independent_noise_bootstrap_matches_curvature():
    ds = _per_load(30, 4, load_noise=0.3, seed=3)
    f = fit_profiles(ds, map_size=3, n_boot=60)
    g = fit_profiles(ds, map_size=3, n_boot=60, boot_levels="layers+loads")
    assert "30 layers" in f.attrs["uncertainty_method"]
    for k in ("tau", "T", "R", "nu21"):
        ratio = float(f[f"{k}_stderr"]) / float(f[f"{k}_curvature_se"])
        # white noise and the right model: the curvature is exact; 60 resamples of 30
        # layers know a standard error to ~15 % (3 standard deviations: 0.55 - 1.45)
        assert 0.55 < ratio < 1.45, (k, ratio)
        # resampling the loads again inside the drawn layers counts their variance twice
        two = float(g[f"{k}_stderr"]) / float(f[f"{k}_stderr"])
        assert 1.1 < two < 1.8, (k, two)


def test_layer_to_layer_spread_seen_by_bootstrap_only():
    # layers whose tau differ by 4 degrees (standard deviation): the error of the mean tau
    # of 8 layers is about 4 / sqrt(8) = 1.4 degrees whatever the loads' noise; the
    # curvature sees only the loads' noise around the mean profile
    ds = _per_load(8, 15, load_noise=0.1, layer_tau_spread=4.0, seed=5)
    f = fit_profiles(ds, map_size=3, n_boot=60)
    se, curv = float(f["tau_stderr"]), float(f["tau_curvature_se"])
    assert se > 2 * curv, (se, curv)
    assert 0.5 * 4.0 / math.sqrt(8) < se < 2.0 * 4.0 / math.sqrt(8), se


def test_seeded_and_bit_identical():
    ds = _per_load(3, 6, load_noise=0.3, layer_tau_spread=2.0, seed=7)
    a = fit_profiles(ds, map_size=3, n_boot=8, boot_seed=11)
    b = fit_profiles(ds, map_size=3, n_boot=8, boot_seed=11)
    c = fit_profiles(ds, map_size=3, n_boot=8, boot_seed=12)
    assert np.array_equal(a["bootstrap"].values, b["bootstrap"].values)
    assert float(a["tau_stderr"]) == float(b["tau_stderr"])
    assert not np.array_equal(a["bootstrap"].values, c["bootstrap"].values)
    assert a.attrs["n_boot"] == 8 and a["bootstrap"].sizes["boot"] == 8


def test_no_bootstrap():
    ds = _per_load(2, 4, load_noise=0.3, seed=1)
    f = fit_profiles(ds, map_size=3, n_boot=0)
    assert math.isnan(float(f["tau_stderr"])) and float(f["tau_curvature_se"]) > 0
    with pytest.raises(ValueError, match="n_boot"):
        fit_profiles(ds, map_size=3, n_boot=-1)
