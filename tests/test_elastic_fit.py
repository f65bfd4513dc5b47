"""The elastic fit (incline.elastic.fit): recovery of known materials from synthetic
noisy profiles, the output dataset, bad input, the command line (issue 3)."""
import math

import numpy as np
import pytest
import xarray as xr

from incline import io
from incline.cli import main
from incline.elastic import fit_profiles, table1_parameters
from incline.elastic import response_profiles
from incline.elastic.fit import SlabModel, synthetic_profiles

T61 = np.linspace(-3.0, 3.0, 61)

# Noise: per-load spread 0.1 of the sigma_nn peak, 120 loads (the paper averages 120-150):
# the means carry 0.9 % noise, and the fit's standard errors are ~0.2-0.7 degree for tau
# and ~0.5-1 % for R and T, so the bounds (2 degrees, 3 %) sit at >= 3 standard
# errors. At twice that noise the errors on T reached 3.4 % (2 standard errors) for one
# case: the 3 % bound needs noise below about 1 % on the means.
# test_errors_follow_the_reported_uncertainty checks the larger-noise case statistically.
REL_STD = 0.1
CASES = {
    **{f"table1_{prep}{int(alpha)}": {**table1_parameters(alpha, prep), "depth": 1.0}
       for alpha, prep in ((0.0, "GG"), (0.0, "RL"), (0.0, "AV"), (20.0, "GG"), (20.0, "AV"))},
    "tau60_depth0.9_wF": dict(tau=60.0, R=0.55, T=0.6, nu21=0.15, depth=0.9, w_F=0.18),
    "tau88_distinct_periodic": dict(tau=88.0, R=1.1, T=0.7, nu21=0.25, depth=1.0, period=6.0),
}


def angle_diff(a, b):
    return abs((a - b + 90.0) % 180.0 - 90.0)


@pytest.fixture(scope="module")
def fits():
    out = {}
    for i, (name, p) in enumerate(CASES.items()):
        ds = synthetic_profiles(**p, t=T61, rel_std=REL_STD, n_loads=120, seed=10 + i)
        out[name] = (p, fit_profiles(ds, map_size=5))
    return out


@pytest.mark.parametrize("name", list(CASES))
def test_recovers_known_material(fits, name):
    p, f = fits[name]
    p = {k: v for k, v in p.items() if k not in ("w_F", "period")}
    assert angle_diff(float(f["tau"]), p["tau"]) <= 2.0
    assert float(f["R"]) == pytest.approx(p["R"], rel=0.03)
    assert float(f["T"]) == pytest.approx(p["T"], rel=0.03)
    # the errors are consistent with the reported standard errors
    assert angle_diff(float(f["tau"]), p["tau"]) < 4 * float(f["tau_stderr"])
    for k in ("R", "T", "nu21"):
        assert abs(float(f[k]) - p[k]) < 4 * float(f[f"{k}_stderr"]), k


def test_errors_follow_the_reported_uncertainty():
    # three times the noise: the bounds are not expected, but each error must lie
    # within four of the fit's own standard errors
    p = dict(tau=88.0, R=1.1, T=0.7, nu21=0.25)
    f = fit_profiles(synthetic_profiles(**p, t=T61, rel_std=0.3, seed=16), map_size=3)
    assert angle_diff(float(f["tau"]), p["tau"]) < 4 * float(f["tau_stderr"])
    for k in ("R", "T", "nu21"):
        assert abs(float(f[k]) - p[k]) < 4 * float(f[f"{k}_stderr"]), k


def test_output_dataset_layout(fits):
    p, f = fits["table1_GG20"]
    assert f["Delta_tau"].shape == (180,)
    np.testing.assert_array_equal(f["tau_grid"].values, np.arange(180.0))
    # the refined minimum is below every grid point, and the curve's minimum is near it
    assert float(f["Delta_min"]) <= float(f["Delta_tau"].min()) + 1e-12
    j = int(np.argmin(f["Delta_tau"].values))
    assert angle_diff(float(f["tau_grid"][j]), float(f["tau"])) <= 1.0
    # Delta(tau) is not flat: the wrong axes are clearly worse (the paper's Fig. 3b)
    assert float(f["Delta_tau"].max()) > 2 * float(f["Delta_min"])
    # noise-only misfit: reduced chi^2 with the errors of the mean is about 1
    assert 0.7 < float(f["chi2_reduced"]) < 1.3
    for v in f.variables.values():
        assert "long_name" in v.attrs, v.name
        assert v.dtype.kind not in "fiu" or "units" in v.attrs, v.name   # labels: no units
    assert f["tau"].attrs["ancillary_variables"] == "tau_stderr"
    for k in ("G_over_E1", "E2_over_E1", "nu12"):
        assert np.isfinite(float(f[k])) and float(f[f"{k}_stderr"]) > 0
    assert f["Delta_RT"].dims == ("R_grid", "T_grid")
    # sigma_fit reproduces the best parameters' profiles
    assert f["sigma_fit"].dims == ("theta", "component", "t")


def test_global_minimum_over_a_multimodal_delta_tau(fits):
    # Nearly isotropic moduli (T ~ 0.8-0.9, R != sqrt(T)) give Delta(tau) a minimum every
    # ~45 degrees (measured: AV alpha=20 minima at 4, 49, 94, 139 deg, depths 0.280,
    # 0.280, 0.269, 0.280); the fit must pick the deepest, at the true tau.
    for name in ("table1_AV20", "table1_GG0"):
        p, f = fits[name]
        d = f["Delta_tau"].values
        minima = [i for i in range(180) if d[i] < d[i - 1] and d[i] <= d[(i + 1) % 180]]
        assert len(minima) >= 3, minima
        assert min(angle_diff(minima[0], m) for m in minima[1:]) > 20
        assert float(f["Delta_min"]) <= d.min() + 1e-12
        assert angle_diff(float(f["tau"]), p["tau"]) <= 2.0
        second = sorted(d[minima])[1]
        assert second > float(f["Delta_min"])       # a distinct, worse local minimum


def test_fit_model_matches_response_profiles():
    # the fit's looser, cached quadrature against the public function (1e-10): the
    # truncation e^-20 and 14 rad panels leave ~1e-8 of the peak
    kw = dict(tau=66.0, R=0.76, T=0.49, nu21=0.17)
    for depth, w_F in ((1.0, 0.0), (0.9, 0.18)):
        m = SlabModel((0.0, -60.0), T61, depth, w_F).profiles(**kw)
        for i, th in enumerate((0.0, -60.0)):
            ref = response_profiles(T61, theta=th, depth=depth, w_F=w_F, **kw)
            peak = np.abs(ref["nn"]).max()
            for j, c in enumerate(("nn", "tn", "tt")):
                assert np.abs(m[i, j] - ref[c]).max() < 1e-7 * peak


def test_periodic_model_is_the_sum_over_images():
    # Poisson summation against the brute-force sum of the infinite-slab profiles over
    # images m = -12..12 (tails e^{-0.9 |t|/h}: beyond 12 periods of 4 h, < 1e-18)
    kw = dict(tau=66.0, R=0.76, T=0.49, nu21=0.17)
    P, t = 4.0, np.linspace(-2.0, 2.0, 21)
    per = SlabModel((-60.0,), t, 1.0, 0.1, period=P).profiles(**kw)[0]
    ref = {c: 0.0 for c in ("nn", "tn", "tt")}
    for m in range(-12, 13):
        r = response_profiles(t + m * P, theta=-60.0, w_F=0.1, **kw)
        ref = {c: ref[c] + r[c] for c in ref}
    peak = np.abs(ref["nn"]).max()
    for j, c in enumerate(("nn", "tn", "tt")):
        assert np.abs(per[j] - ref[c]).max() < 1e-7 * peak
    # the images matter at this period
    single = response_profiles(t, theta=-60.0, w_F=0.1, **kw)
    assert np.abs(single["nn"] - ref["nn"]).max() > 1e-3 * peak


def _good():
    return synthetic_profiles(tau=66.0, R=0.76, T=0.49, nu21=0.17, t=np.linspace(-2, 2, 21),
                              theta=(0.0, -60.0))


@pytest.mark.parametrize("breaker, words", [
    (lambda ds: ds.sel(component=["nn", "tn"]), "lacks component"),
    (lambda ds: ds.drop_vars("sigma_std"), "no variable 'sigma_std'"),
    (lambda ds: ds.assign(sigma_std=ds["sigma_std"].where(ds["t"] != 0.0, 0.0)), "finite and > 0"),
    (lambda ds: ds.assign(sigma_std=ds["sigma_std"].where(ds["t"] != 0.0)), "finite and > 0"),
    (lambda ds: ds.assign(sigma=ds["sigma"].where(ds["t"] < 1.0)), "sigma must be finite"),
    (lambda ds: ds.assign(sigma_std=ds["sigma_std"].rename(t="t2")), "dimensions"),
    (lambda ds: ds.assign_coords(t=ds["t"].values[::-1]), "strictly increasing"),
    (lambda ds: ds.assign_attrs(depth=1.5), "depth"),
    (lambda ds: ds.assign_attrs(n_loads=0), "n_loads"),
])
def test_bad_input_is_a_clear_error(breaker, words):
    ds = breaker(_good())
    with pytest.raises(ValueError, match=words):
        fit_profiles(ds)


def test_missing_depth_attribute():
    ds = _good()
    del ds.attrs["depth"]
    with pytest.raises(ValueError, match="depth"):
        fit_profiles(ds)


def test_command_line_fit(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "0")
    p = dict(tau=93.0, R=0.7926, T=0.8, nu21=0.2)
    ds = synthetic_profiles(**p, t=np.linspace(-3, 3, 31), theta=(0.0, -60.0),
                            rel_std=0.1, seed=5)
    src = io.write_netcdf(ds, tmp_path / "profiles.nc", prep="GG", alpha=0.0)
    out = tmp_path / "fit.nc"
    assert main(["fit", str(src), "--out", str(out)]) == 0
    f = io.read_netcdf(out)
    assert angle_diff(float(f["tau"]), p["tau"]) <= 2.0
    assert f.attrs["prep"] == "GG" and "git_commit" in f.attrs
    # bad input through the command line: exit status 2 and one clear line
    bad = io.write_netcdf(ds.drop_vars("sigma_std"), tmp_path / "bad.nc")
    assert main(["fit", str(bad), "--out", str(tmp_path / "x.nc")]) == 2
    assert "sigma_std" in capsys.readouterr().err
    assert not (tmp_path / "x.nc").exists()


def test_angles_with_fewer_than_two_loads_are_left_out():
    """Incremental responses leave out loads without a quasi-static path: an angle with a
    single load (no standard deviation) or none is not fitted; the others are, as if alone."""
    from incline.elastic.fit import _profiles_arrays
    ds = synthetic_profiles(tau=66.0, R=0.76, T=0.49, nu21=0.17, t=np.linspace(-2, 2, 21),
                            theta=(0.0, -60.0, 60.0))
    ds["n_loads_used"] = ("theta", np.array([20, 1, 20]))
    ds["sigma_std"][1] = np.nan                       # what reduce_profiles writes for 1 load
    theta, _, s, d, *_ = _profiles_arrays(ds)
    np.testing.assert_array_equal(theta, [0.0, 60.0])
    ref = _profiles_arrays(ds.isel(theta=[0, 2]).drop_vars("n_loads_used"))
    np.testing.assert_array_equal(s, ref[2]); np.testing.assert_array_equal(d, ref[3])
    ds["n_loads_used"] = ("theta", np.array([1, 0, 1]))
    with pytest.raises(ValueError, match="2 or more loads"):
        fit_profiles(ds)
