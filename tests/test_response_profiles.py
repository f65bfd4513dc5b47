"""Bottom profiles: sum rules (hand-built force field, linear response), symmetry, the
Profiles dataset, the command line, the dynamic contract."""

import numpy as np
import pytest

from incline import cli, io
from incline.response import reduce_profiles, respond, response_field
from incline.response.coarse import Contacts, force_vectors, tn_components
from incline.response.profiles import bottom_strip, period_integrals, profile_points, strip_profiles
from incline.response.synthetic import jittered_packing, triangular_stack


def _cone_response(ds, load, theta):
    """Hand-built response of the stack: from the top down, each grain passes the force it
    receives (plus the load) to its two lower contacts, split exactly (2 x 2 solve)."""
    ci = ds.contact_i.values; cj = ds.contact_j.values
    n = np.column_stack([ds.nx.values, ds.ny.values]); t = np.column_stack([-n[:, 1], n[:, 0]])
    N = ds.sizes["grain"]
    incoming = np.zeros((N, 2))
    th = np.deg2rad(theta)
    incoming[load] = [np.sin(th), -np.cos(th)]
    dfn = np.zeros(ci.size)
    for g in np.argsort(-ds.y.values):
        if ds.fixed.values[g]:
            continue
        below = np.flatnonzero(cj == g)
        # force on g from its lower contacts balances what it receives
        dfn[below] = np.linalg.solve(n[below].T, -incoming[g])
        for c in below:
            incoming[ci[c]] -= dfn[c] * n[c]        # reaction on the lower grain
    return dfn, np.zeros_like(dfn)


@pytest.mark.parametrize("theta", [0.0, -60.0, 35.0])
def test_sum_rules_hand_built_force_field(theta):
    ds = triangular_stack(40, 8, alpha=0.0)
    h, L = ds.attrs["h"], ds.attrs["L"]
    load = int(np.argmax(ds.y.values))
    dfn, dft = _cone_response(ds, load, theta)
    c = Contacts.from_layer(ds)
    f_t, f_n = tn_components(*force_vectors(ds.nx.values, ds.ny.values, dfn, dft))
    strip = bottom_strip(ds)
    s_nn, s_tn = period_integrals(c, f_t, f_n, ds.x.values[load], strip["depth_n"], w=6.0, b=1.0)
    # exact force balance: only round-off
    assert s_nn == pytest.approx(np.cos(np.deg2rad(theta)), abs=1e-12)
    assert s_tn == pytest.approx(np.sin(np.deg2rad(theta)), abs=1e-12)
    # the profile grid over exactly one period (L / h wide): the trapezoid rule on samples
    # L/120 apart of Gaussians of std w/sqrt(2) = 4.2 is exact to far below 1e-8
    tau = np.linspace(-0.5 * L / h, 0.5 * L / h, 121)
    prof = strip_profiles(c, f_t, f_n, profile_points(ds.x.values[load], tau, h), strip["depth_n"],
                          w=6.0, b=1.0)
    assert np.trapezoid(prof[0], tau * h) == pytest.approx(np.cos(np.deg2rad(theta)), abs=1e-8)
    assert np.trapezoid(prof[1], tau * h) == pytest.approx(np.sin(np.deg2rad(theta)), abs=1e-8)


@pytest.fixture(scope="module")
def packing():
    return jittered_packing(36, 10, seed=7, frac_sliding=0.05)


@pytest.fixture(scope="module")
def balanced():
    """A layer in exact equilibrium: `incline respond` refuses unbalanced static layers."""
    return triangular_stack(24, 10)


def test_sum_rules_linear_response(packing):
    r = respond(packing, [0.0, -60.0, 60.0], 4, seed=1)
    th = np.deg2rad(r.theta.values)
    # exact up to the solver residual (~1e-15) and the kernel cut-off (1e-13)
    np.testing.assert_allclose(r.sum_nn.values, np.broadcast_to(np.cos(th), r.sum_nn.shape), atol=1e-10)
    np.testing.assert_allclose(r.sum_tn.values, np.broadcast_to(np.sin(th), r.sum_tn.shape), atol=1e-10)
    assert r.residual.max() < 1e-12
    assert r.attrs["depth"] == pytest.approx(1 - 0.5 / r.attrs["h"])
    assert (r.n_sliding > 0).all()


def test_profiles_do_not_depend_on_F0(packing):
    a = respond(packing, [30.0], 3, seed=2, F0=1.0)
    b = respond(packing, [30.0], 3, seed=2, F0=0.25)
    np.testing.assert_allclose(a.sigma.values, b.sigma.values, rtol=1e-10, atol=1e-13)


def _mirror(ds):
    m = ds.copy(deep=True)
    L = ds.attrs["L"]
    m["x"] = np.mod(L - ds.x, L)
    m["nx"] = -ds.nx
    m["ft"] = -ds.ft
    return m


def test_mirror_image_packing_gives_mirror_profiles(packing):
    r = respond(packing, [0.0, 40.0], 3, seed=3)
    g = r.load_grain.values
    m = respond(_mirror(packing), [0.0, -40.0], load_grains=g)
    s, sm = r.sigma, m.sigma
    flip = sm.isel(t=slice(None, None, -1)).values
    # theta -> -theta, t -> -t: nn and tt even, tn odd
    np.testing.assert_allclose(flip[:, :, 0], s.values[:, :, 0], atol=1e-10)
    np.testing.assert_allclose(flip[:, :, 2], s.values[:, :, 2], atol=1e-10)
    np.testing.assert_allclose(flip[:, :, 1], -s.values[:, :, 1], atol=1e-10)


def test_symmetric_stack_gives_symmetric_profile():
    ds = triangular_stack(30, 10, alpha=0.0)
    load = int(np.argmax(ds.y.values))
    r = respond(ds, [0.0], load_grains=[load]).sigma.isel(load=0, theta=0)
    np.testing.assert_allclose(r.sel(component="nn").values, r.sel(component="nn").values[::-1], atol=1e-10)
    np.testing.assert_allclose(r.sel(component="tn").values, -r.sel(component="tn").values[::-1], atol=1e-10)
    assert r.sel(component="nn").max() > 0.1


def test_flowing_layer_gives_no_load_and_is_skipped(packing):
    flow = packing.copy()
    flow.attrs = dict(packing.attrs, outcome="flowing")
    rf = respond(flow, [0.0, 60.0], 3)
    assert rf.sizes["load"] == 0 and rf.attrs["outcome"] == "flowing"
    r1 = respond(packing, [0.0, 60.0], 3, seed=1)
    r2 = respond(jittered_packing(36, 10, seed=8), [0.0, 60.0], 2, seed=1)
    p = reduce_profiles([r1, rf, r2])
    assert p.attrs["n_layers"] == 2 and p.attrs["n_layers_flowing"] == 1 and p.attrs["n_loads"] == 5
    allv = np.concatenate([r1.sigma.values, r2.sigma.values])
    np.testing.assert_allclose(p.sigma.values, allv.mean(0), rtol=1e-14)
    np.testing.assert_allclose(p.sigma_std.values, allv.std(0, ddof=1), rtol=1e-12)
    assert p.sigma.dims == ("theta", "component", "t")
    assert p.sigma_std.dims == ("theta", "component", "t")
    assert list(p.component.values) == ["nn", "tn", "tt"]
    for v in ("sigma", "sigma_std", "theta", "t", "component"):
        assert "units" in p[v].attrs and "long_name" in p[v].attrs
    assert p.sigma.attrs["units"] == "1" and p.theta.attrs["units"] == "degree"
    for a in ("h", "depth", "n_loads", "n_layers"):
        assert a in p.attrs
    assert 0 < p.attrs["depth"] <= 1
    with pytest.raises(ValueError, match="disagree"):
        reduce_profiles([r1, respond(packing, [0.0, 30.0], 2)])
    with pytest.raises(ValueError, match="no profile"):
        reduce_profiles([rf])


def test_cli_respond_and_profiles(tmp_path, monkeypatch, balanced):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "0")
    lay = io.write_netcdf(balanced, tmp_path / "layer.nc")
    outs = []
    for seed in (1, 2):
        o = tmp_path / f"resp{seed}.nc"
        assert cli.main(["respond", str(lay), "--theta", "0", "-60", "--loads", "3",
                         "--seed", str(seed), "--out", str(o)]) == 0
        outs.append(str(o))
    back = io.read_netcdf(outs[0])
    assert back.sigma.dims == ("load", "theta", "component", "t") and back.sizes["t"] == 121
    for k in ("incline_version", "git_commit", "config_sha256", "created", "prep", "alpha"):
        assert k in back.attrs
    prof = tmp_path / "profiles.nc"
    assert cli.main(["profiles", *outs, "--out", str(prof)]) == 0
    p = io.read_netcdf(prof)
    assert p.attrs["n_loads"] == 6 and p.attrs["n_layers"] == 1 and p.attrs["n_files"] == 2
    np.testing.assert_allclose(p.theta.values, [0.0, -60.0])
    assert p.attrs["load_rule"] == "depth band" and p.attrs["load_depth"] > 1.0


@pytest.mark.parametrize("opts,rule", [(["--load-depth", "0", "1"], "depth band"),
                                       (["--surface-tol", "0.5"], "top layer")])
def test_cli_load_depth_options(tmp_path, balanced, opts, rule):
    from incline.response.loads import choose_load_grains, load_depths
    packing = balanced
    lay = io.write_netcdf(packing, tmp_path / "layer.nc")
    o = tmp_path / "resp.nc"
    assert cli.main(["respond", str(lay), "--theta", "0", "--loads", "4", "--seed", "3",
                     *opts, "--out", str(o)]) == 0
    r = io.read_netcdf(o)
    assert r.attrs["load_rule"] == rule
    kw = ({"depth_min": 0.0, "depth_max": 1.0} if rule == "depth band" else {"surface_tol": 0.5})
    assert r.load_grain.values.tolist() == choose_load_grains(packing, 4, 3, **kw).tolist()
    if rule == "depth band":
        assert (load_depths(packing)[r.load_grain.values] <= 1.0).all()


@pytest.mark.parametrize("baseline,geometry", [("static", "baseline"), ("relaxed", "baseline"),
                                               ("static", "own")])
def test_dynamic_post_processing(monkeypatch, packing, baseline, geometry):
    """A stand-in relaxation whose states carry the linear answer (same positions, forces
    plus the linear changes) must give the linear profiles, for either baseline and
    either geometry of the dynamic method."""
    from incline.response import dynamic
    from incline.response.linear import LinearResponse
    lr = LinearResponse(packing)

    def respond_dynamic(ds, load_grains, thetas, F0, **kw):
        ch, _, _ = lr.point_loads(load_grains, thetas, F0)
        out = []
        for g in range(len(load_grains)):
            row = []
            for m in range(len(thetas)):
                st = {k: ds[k].values for k in ("x", "y", "contact_i", "contact_j", "nx", "ny")}
                st.update(fn=ds.fn.values + ch["dfn"][g, m], ft=ds.ft.values + ch["dft"][g, m])
                row.append(st)
            out.append(row)
        return out

    monkeypatch.setattr(dynamic, "respond_dynamic", respond_dynamic)
    d = respond(packing, [0.0, 60.0], 2, method="dynamic", seed=4, dynamic_baseline=baseline,
                dynamic_geometry=geometry)
    lin = respond(packing, [0.0, 60.0], 2, method="linear", seed=4)
    # after minus before of stresses ~ 10 <m> g / <d>, round-off ~ 1e-14 of those
    np.testing.assert_allclose(d.sigma.values, lin.sigma.values, atol=1e-10)
    np.testing.assert_allclose(d.sum_nn.values, lin.sum_nn.values, atol=1e-10)
    assert d.attrs["method"] == "dynamic" and d.attrs["dynamic_baseline"] == baseline
    assert d.attrs["dynamic_geometry"] == geometry
    assert (d.n_slid.values == -1).all()          # the stand-in reports no diagnostics


def test_full_field_and_stored_forces(packing):
    r = respond(packing, [20.0], 2, seed=5, store_forces=True)
    g = int(r.load_grain[0])
    f = response_field(packing, g, 20.0, np.arange(0.0, packing.attrs["L"], 2.0), [1.0, 3.0, 5.0, 7.0],
                       w=3.0)
    assert f.dims == ("component", "n", "t") and list(f.component.values) == ["tt", "tn", "nt", "nn"]
    # the stored force changes are those the field is built from
    c = Contacts.from_layer(packing)
    f_t, f_n = tn_components(*force_vectors(packing.nx.values, packing.ny.values,
                                            r.dfn.values[0, 0], r.dft.values[0, 0]))
    from incline.response.coarse import stress_at
    pt, pn = f.t.values[::3], f.n.values[2]
    np.testing.assert_allclose(stress_at(c, f_t, f_n, pt, pn, w=3.0)[3],
                               f.sel(component="nn").values[2, ::3], rtol=1e-12, atol=1e-15)
    # any line between the load and the substrate centres carries the whole load
    s_nn, s_tn = period_integrals(c, f_t, f_n, 0.0, 0.5 * packing.attrs["h"], w=3.0, b=0.0)
    assert s_nn == pytest.approx(np.cos(np.deg2rad(20.0)), abs=1e-10)
    assert s_tn == pytest.approx(np.sin(np.deg2rad(20.0)), abs=1e-10)


def test_coulomb_corrected_response_keeps_the_sum_rules(packing):
    r = respond(packing, [0.0, 60.0], 3, seed=1, slip_iterations=3)
    th = np.deg2rad(r.theta.values)
    ok = r.coulomb_status.values != 2
    assert ok.any()
    np.testing.assert_allclose(r.sum_nn.values[ok], np.broadcast_to(np.cos(th), ok.shape)[ok], atol=1e-10)
    np.testing.assert_allclose(r.sum_tn.values[ok], np.broadcast_to(np.sin(th), ok.shape)[ok], atol=1e-10)
    assert r.attrs["coulomb_correction"] == 3 and "n_slid" in r and "n_opened" in r


def test_load_batches_of_one_layer_count_as_one_layer(packing):
    from incline.response.loads import choose_load_grains
    g = choose_load_grains(packing, 4, 1)
    a = respond(packing, [0.0], load_grains=g[:2])
    b = respond(packing, [0.0], load_grains=g[2:])
    whole = respond(packing, [0.0], load_grains=g)
    p = reduce_profiles([a, b])
    assert p.attrs["n_layers"] == 1 and p.attrs["n_files"] == 2 and p.attrs["n_loads"] == 4
    np.testing.assert_allclose(p.sigma.values, reduce_profiles([whole]).sigma.values, rtol=1e-13)
    with pytest.raises(ValueError, match="two response files"):
        reduce_profiles([a, a])


def test_incremental_response_keeps_the_sum_rules_and_its_diagnostics(packing):
    r = respond(packing, [0.0, 60.0], 3, seed=1, method="incremental", F0=5.0)
    th = np.deg2rad(r.theta.values)
    ok = r.path_status.values == 0
    assert ok.any() and r.attrs["method"] == "incremental"
    np.testing.assert_allclose(r.sum_nn.values[ok], np.broadcast_to(np.cos(th), ok.shape)[ok], atol=1e-8)
    np.testing.assert_allclose(r.sum_tn.values[ok], np.broadcast_to(np.sin(th), ok.shape)[ok], atol=1e-8)
    assert np.isnan(r.sigma.values[~ok]).all() and np.isfinite(r.sigma.values[ok]).all()
    for k in ("path_lam", "path_events", "n_slid", "n_opened", "n_closed", "u_max",
              "path_unresolved"):
        assert r[k].dims == ("load", "theta")
    assert (r.path_lam.values[ok] == 1.0).all()


def test_loads_without_a_finite_profile_are_left_out_per_theta(packing):
    r = respond(packing, [0.0, 60.0], 4, seed=1)
    full = reduce_profiles([r])
    cut = r.copy(deep=True)
    cut["sigma"].values[1, 1] = np.nan                     # one load at theta = 60
    p = reduce_profiles([cut])
    assert p.n_loads_used.values.tolist() == [4, 3] and p.attrs["n_loads_excluded"] == 1
    assert (full.n_loads_used.values == 4).all() and full.attrs["n_loads_excluded"] == 0
    np.testing.assert_array_equal(p.sigma.values[0], full.sigma.values[0])
    keep = [0, 2, 3]
    np.testing.assert_allclose(p.sigma.values[1], r.sigma.values[keep, 1].mean(axis=0), rtol=1e-12)
    np.testing.assert_allclose(p.sigma_std.values[1], r.sigma.values[keep, 1].std(axis=0, ddof=1),
                               rtol=1e-12)
    np.testing.assert_allclose(p.sigma_sem.values[1], p.sigma_std.values[1] / np.sqrt(3), rtol=1e-12)


def test_cli_incremental_method(tmp_path, balanced):
    lay = io.write_netcdf(balanced, tmp_path / "layer.nc")
    o = tmp_path / "resp.nc"
    assert cli.main(["respond", str(lay), "--theta", "0", "60", "--loads", "2", "--seed", "1",
                     "--method", "incremental", "--F0", "5", "--out", str(o)]) == 0
    back = io.read_netcdf(o)
    assert back.attrs["method"] == "incremental" and "path_status" in back
    prof = tmp_path / "profiles.nc"
    assert cli.main(["profiles", str(o), "--out", str(prof)]) == 0
    p = io.read_netcdf(prof)
    assert p.attrs["method"] == "incremental"
    assert p.n_loads_used.values.tolist() == (back.path_status.values == 0).sum(axis=0).tolist()


def test_an_angle_with_one_load_or_none_left(packing):
    r = respond(packing, [0.0, 60.0], 3, seed=1)
    cut = r.copy(deep=True)
    cut["sigma"].values[:, 1] = np.nan                     # no load left at theta = 60
    cut["sigma"].values[1:, 0] = np.nan                    # one load left at theta = 0
    p = reduce_profiles([cut])
    assert p.n_loads_used.values.tolist() == [1, 0]
    np.testing.assert_array_equal(p.sigma.values[0], r.sigma.values[0, 0])
    assert np.isnan(p.sigma_std.values).all() and np.isnan(p.sigma.values[1]).all()
    allnan = r.copy(deep=True)
    allnan["sigma"].values[:] = np.nan
    with pytest.raises(ValueError, match="no load with a finite profile"):
        reduce_profiles([allnan])
