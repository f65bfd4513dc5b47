"""Preparation protocols on small systems (issue 4)."""
import dataclasses

import numpy as np
import pytest

from incline.cli import main
from incline.dem.state import simulation_from_layer
from incline.io import read_netcdf
from incline.prepare import PrepareConfig, prepare_layer
from incline.prepare.alpha_c import critical_angle, static_fraction
from incline.prepare.measure import BULK_BOTTOM, BULK_TOP

N = 120


def _check_static(ds):
    assert ds.attrs["outcome"] == "static"
    sim = simulation_from_layer(ds)
    mob = sim.fixed == 0
    fx, fy, tq = sim.pair_force_check()
    gx, gy = sim.gravity
    wgt = sim.mass[mob]
    tol = ds.attrs["prep_force_tol"]
    assert np.max(np.hypot(fx[mob] + wgt * gx, fy[mob] + wgt * gy) / wgt) < tol
    assert np.max(np.abs(tq[mob]) / (wgt * sim.radius[mob])) < tol
    assert np.all(np.abs(ds.ft.values) <= ds.attrs["mu"] * ds.fn.values * (1 + 1e-9))
    # a dense disc packing; NaN fails every comparison below
    assert 0.7 < ds.attrs["phi_layer"] < 0.9
    if ds.attrs["h"] > BULK_BOTTOM + BULK_TOP:
        assert 0.7 < ds.attrs["phi_bulk"] < 0.9
    else:                                   # no bulk band in so thin a layer
        assert np.isnan(ds.attrs["phi_bulk"]) and np.isnan(ds.attrs["Z_bulk"])
    assert ds.attrs["h"] > 4
    # static means static without any damping: 5 time units of the layer's own dynamics
    # (contact damping only) move no grain by more than 1e-3 <d>
    x0, y0 = sim.unwrapped_x(), sim.y.copy()
    sim.run(int(round(5.0 / sim.dt)), gamma=0.0)
    assert np.max(np.hypot(sim.unwrapped_x() - x0, sim.y - y0)[mob]) < 1e-3


@pytest.mark.parametrize("prep", ["RL", "AV", "GG"])
@pytest.mark.parametrize("alpha", [0.0, 10.0])
def test_protocol_reaches_a_balanced_static_layer(prep, alpha):
    ds = prepare_layer(PrepareConfig(prep=prep, alpha=alpha, n_grains=N, seed=1))
    _check_static(ds)
    assert ds.attrs["alpha"] == alpha


def test_same_seed_same_layer_and_other_seed_differs():
    a = prepare_layer(PrepareConfig(prep="RL", alpha=5.0, n_grains=N, seed=3))
    b = prepare_layer(PrepareConfig(prep="RL", alpha=5.0, n_grains=N, seed=3))
    c = prepare_layer(PrepareConfig(prep="RL", alpha=5.0, n_grains=N, seed=4))
    for v in ("x", "y", "fn", "ft"):
        np.testing.assert_array_equal(a[v].values, b[v].values)
    assert not np.array_equal(a["x"].values, c["x"].values)


def test_supercritical_angle_ends_flowing():
    ds = prepare_layer(PrepareConfig(prep="RL", alpha=35.0, n_grains=N, seed=1, max_time=60.0,
                                     flow_detect="off"))
    assert ds.attrs["outcome"] == "flowing"
    assert ds.attrs["sim_time"] == pytest.approx(60.0, abs=0.1)


def test_steady_flow_criterion_on_synthetic_samples():
    """The criterion holds for a steady or accelerating flow held over the window, never for
    a decelerating one, one that dips below the level, or before a whole window has passed."""
    from incline.prepare.flowing import steady_flow
    t = np.arange(1, 41) * 2.5                      # 100 time units of samples
    par = dict(window=50.0, ke_min=1.0, vx_min=0.1, trend_tol=0.05)
    steady = 2.0 + 0.05 * np.sin(t)
    got = steady_flow(t, steady, np.sqrt(steady), 0.0, *par.values())
    assert got is not None and got[0] == pytest.approx(steady[t >= t[-1] - 50].min())
    assert steady_flow(t, 2.0 + 0.01 * t, np.full(t.size, 1.0), 0.0, *par.values()) is not None
    assert steady_flow(t, 3.0 - 0.01 * t, np.full(t.size, 1.0), 0.0, *par.values()) is None   # -23 %
    dip = steady.copy()
    dip[-5] = 0.5
    assert steady_flow(t, dip, np.full(t.size, 1.0), 0.0, *par.values()) is None
    assert steady_flow(t, steady, np.full(t.size, 1.0), 60.0, *par.values()) is None   # stretch too short
    assert steady_flow(t, steady, np.full(t.size, 0.05), 0.0, *par.values()) is None   # not moving downhill


def test_flowing_layer_called_early_in_shadow_and_on_modes():
    """Shadow: the call is recorded, the run goes on to today's answer (flowing at max_time)
    with the same trajectory as without the watch; on: the layer ends flowing at the call."""
    kw = dict(prep="RL", alpha=35.0, n_grains=N, seed=1, max_time=80.0, flow_window=20.0)
    off = prepare_layer(PrepareConfig(flow_detect="off", **kw))
    sh = prepare_layer(PrepareConfig(flow_detect="shadow", **kw))
    on = prepare_layer(PrepareConfig(flow_detect="on", **kw))
    np.testing.assert_array_equal(off["x"].values, sh["x"].values)
    assert sh.attrs["outcome"] == on.attrs["outcome"] == "flowing"
    t_call = sh.attrs["info_flow_called_time"]
    assert 20.0 <= t_call < 80.0
    assert sh.attrs["sim_time"] == pytest.approx(80.0, abs=0.1)
    assert on.attrs["info_flow_called_time"] == t_call
    assert on.attrs["sim_time"] == pytest.approx(t_call)
    assert on.attrs["info_flow_called_ke"] >= 1.0 and on.attrs["info_flow_called_vx"] >= 0.1
    t, ke = sh["flow_t"].values, sh["flow_ke"].values
    assert np.all(ke[(t >= t_call - 20.0) & (t <= t_call)] >= 1.0)
    assert "flow_t" not in on and "info_flow_called_time" not in off.attrs


def test_static_layer_is_never_called_flowing():
    ds = prepare_layer(PrepareConfig(prep="RL", alpha=10.0, n_grains=N, seed=1, flow_detect="shadow"))
    assert ds.attrs["outcome"] == "static"
    assert np.isnan(ds.attrs["info_flow_called_time"])
    assert ds["flow_ke"].values.max() > 0.1        # the rain was watched


def test_av_layer_has_flowed_several_lengths_in_a_steady_flow():
    ds = prepare_layer(PrepareConfig(prep="AV", alpha=5.0, n_grains=N, seed=2))
    assert ds.attrs["info_flow_travel_L"] >= 3.0
    assert ds.attrs["info_mean_travel_L"] >= 3.0
    assert abs(ds.attrs["info_flow_ke_drift"]) < 0.05


def test_av_damping_is_released_before_the_layer_is_called_static():
    cfg = PrepareConfig(prep="AV", alpha=10.0, n_grains=N, seed=2)
    ds = prepare_layer(cfg)
    a = ds.attrs
    assert a["outcome"] == "static"
    # the damped quench took the flow's kinetic energy down by more than two orders of
    # magnitude; the quench switch fired only after the release window of own dynamics
    assert a["info_flow_ke_per_grain"] > 0.1 and a["info_ke_quenched"] < 1e-2 * a["info_flow_ke_per_grain"]
    assert a["info_t_switch"] >= cfg.av_quench_time + cfg.release_time - 1e-9
    assert a["info_t_settle"] >= a["info_t_switch"]


def test_av_at_a_supercritical_angle_ends_flowing():
    ds = prepare_layer(PrepareConfig(prep="AV", alpha=32.0, n_grains=N, seed=1, max_time=60.0))
    assert ds.attrs["outcome"] == "flowing"
    assert ds.attrs["info_t_settle"] == pytest.approx(60.0, abs=0.1)
    assert ds.attrs["info_ke_released"] > 1e-2


def test_ke_drift_measures_steadiness():
    from incline.prepare.avalanche import ke_drift as _ke_drift
    t = np.arange(0.0, 100.0, 1.0)
    assert np.isnan(_ke_drift(t[:30], np.ones(30), 20.0))
    assert _ke_drift(t, np.full(100, 3.0), 20.0) == 0.0
    assert _ke_drift(t, 1.0 + 0.01 * t, 20.0) == pytest.approx(0.2 / 1.695, rel=1e-9)


def test_gg_grains_dropped_in_order_at_random_positions():
    cfg = PrepareConfig(prep="GG", alpha=0.0, n_grains=N, seed=5)
    ds = prepare_layer(cfg)
    rng = np.random.default_rng(5)
    from incline.prepare.box import substrate_and_sizes
    L, _, _ = substrate_and_sizes(cfg, rng)
    xdrop = rng.uniform(0.0, L, N)
    np.testing.assert_array_equal(ds.gg_drop_x.values, xdrop)
    # heights rise as the layer grows: late drops land higher than early ones
    y = ds.gg_drop_y.values
    assert y[-20:].mean() > y[:20].mean() + 2.0


@pytest.mark.parametrize("kw,field", [
    (dict(alpha=45.0), "alpha"), (dict(alpha=-1.0), "alpha"), (dict(prep="XX"), "prep"),
    (dict(n_grains=10), "n_grains"), (dict(mu=-0.1), "mu"),
    (dict(prep="AV", max_time=25.0), "max_time"), (dict(release_time=0.0), "release_time"),
    (dict(flow_detect="maybe"), "flow_detect"), (dict(flow_window=0.0), "flow_window"),
    (dict(flow_trend_tol=1.0), "flow_trend_tol"),
])
def test_bad_input_is_refused_before_simulating(kw, field):
    cfg = PrepareConfig(**{**dict(prep="RL", alpha=0.0, n_grains=N, seed=0), **kw})
    with pytest.raises(ValueError, match=field):
        cfg.validate()


def test_cli_prepare_writes_layer_and_refuses_bad_alpha(tmp_path, capsys):
    out = tmp_path / "layer.nc"
    assert main(["prepare", "--prep", "RL", "--alpha", "0", "--n-grains", "100", "--seed", "0",
                 "--out", str(out)]) == 0
    ds = read_netcdf(out)
    for k in ("x", "y", "radius", "mass", "fixed", "contact_i", "contact_j", "nx", "ny", "fn", "ft"):
        assert k in ds
    for k in ("alpha", "mu", "kn", "kt", "L", "dt", "seed", "prep", "outcome", "h", "phi_bulk",
              "wall_time", "sim_time", "git_commit", "config_sha256"):
        assert k in ds.attrs
    assert main(["prepare", "--prep", "RL", "--alpha", "50", "--n-grains", "100", "--seed", "0",
                 "--out", str(tmp_path / "bad.nc")]) == 2
    assert "alpha" in capsys.readouterr().err
    assert not (tmp_path / "bad.nc").exists()


def test_critical_angle_interpolation_and_width():
    a = np.array([18.0, 19.0, 20.0, 21.0, 22.0])
    f = np.array([1.0, 1.0, 0.75, 0.25, 0.0])
    ac, w = critical_angle(a, f)
    assert ac == pytest.approx(20.5)
    assert w == pytest.approx(3.0)
    rows = [("GG", 20.0, s, "static" if s < 3 else "flowing") for s in range(4)]
    rows += [("GG", 21.0, s, "flowing") for s in range(4)] + [("GG", 19.0, s, "static") for s in range(4)]
    ds = static_fraction(rows)
    assert ds.static_fraction.sel(prep="GG", alpha=20.0) == 0.75
    assert float(ds.alpha_c.sel(prep="GG")) == pytest.approx(20.0 + 0.25 / 0.75)
    assert float(ds.transition_width.sel(prep="GG")) == pytest.approx(2.0)


@pytest.mark.parametrize("prep,stage", [("RL", "rl_natural"), ("AV", "av_flowed"), ("GG", "gg_drops")])
def test_killed_preparation_resumes_from_checkpoint_bit_for_bit(tmp_path, prep, stage):
    from incline.prepare import prepare_to_file
    from incline.prepare.checkpoint import StopAfterStage
    cfg = PrepareConfig(prep=prep, alpha=5.0, n_grains=N, seed=7, gg_checkpoint_every=50)
    ref = prepare_to_file(cfg, tmp_path / "ref.nc")
    out = tmp_path / "layer.nc"
    with pytest.raises(StopAfterStage):
        prepare_to_file(cfg, out, stop_after=stage)
    assert (tmp_path / "layer.nc.ckpt.nc").exists() and not out.exists()
    prepare_to_file(cfg, out)
    assert not (tmp_path / "layer.nc.ckpt.nc").exists()
    a, b = read_netcdf(ref), read_netcdf(out)
    for v in ("x", "y", "vx", "vy", "w", "fn", "ft", "contact_i", "contact_j",
              "flow_t", "flow_ke", "flow_vx", "flow_t0"):   # the flowing watch resumes too
        np.testing.assert_array_equal(a[v].values, b[v].values)
    for v in [v for v in a.data_vars if v.startswith("gg_relax_")]:   # and GG's relaxation records
        np.testing.assert_array_equal(a[v].values, b[v].values)
    assert (prep == "GG") == ("gg_relax_ke" in a)
    assert a.attrs["sim_time"] == b.attrs["sim_time"]


def test_runaway_flow_is_flowing_and_other_failures_are_raised():
    from incline.dem.engine import ERR_BOX, ERR_NAN, ERR_OVERLAP, SimulationError
    from incline.prepare.settle import RUNAWAY_VX
    from incline.prepare.settle import runaway as _runaway
    ds = prepare_layer(PrepareConfig(prep="RL", alpha=0.0, n_grains=N, seed=1))
    sim = simulation_from_layer(ds)
    mob = sim.fixed == 0
    overlap = SimulationError("overlap", ERR_OVERLAP)
    with pytest.raises(SimulationError):          # a layer at rest: a real failure
        _runaway(sim, overlap, {})
    sim.vx[mob] = 2.0 * RUNAWAY_VX                # the whole layer sliding downhill
    info = {}
    assert _runaway(sim, overlap, info) == "flowing"
    assert info["runaway_vx"] == pytest.approx(2.0 * RUNAWAY_VX)
    assert _runaway(sim, SimulationError("box", ERR_BOX), {}) == "flowing"
    with pytest.raises(SimulationError):          # NaN is never a flow
        _runaway(sim, SimulationError("nan", ERR_NAN), {})


@pytest.mark.parametrize("prep", ["RL", "AV"])
def test_a_rain_that_cannot_land_is_raised_not_called_a_runaway_flow(prep):
    """A rain whose landing compresses the deposit beyond the engine's overlap limit (here a
    soft contact, kn = 20, and a fall from 10 <d>: impacts at ~4.5 sqrt(g <d>) overlap
    ~0.7 <d>) fails while the grains still fall, their mean downhill speed already above
    RUNAWAY_VX (g sin 20 deg x 4.6 ~ 1.6): it is raised with what to change, never taken
    for a runaway flow (before: RL "flowing" with info_runaway_time 4.57)."""
    from incline.dem.engine import SimulationError
    cfg = PrepareConfig(prep=prep, alpha=20.0, n_grains=200, seed=1, kn=20.0, rl_y0=10.0,
                        av_flow_alpha=20.0, max_time=60.0)
    with pytest.raises(SimulationError, match="while the rain still falls"):
        prepare_layer(cfg)


def test_a_rain_in_slices_lands_where_the_single_rain_cannot():
    """rl_slices: at kn = 300 <m> g/<d> a 1600-grain rain (h ~ 16) overlaps grains beyond half a
    radius when it lands at once; cut into 4 slices, each added rl_y0 above the deposit, it
    lands and the layer holds. The slices keep the grains, their sizes and indices."""
    from incline.dem.engine import SimulationError
    cfg = PrepareConfig(prep="RL", alpha=0.0, n_grains=1600, seed=1, kn=300.0, max_time=200.0)
    with pytest.raises(SimulationError, match="while the rain still falls"):
        prepare_layer(cfg)
    sliced = prepare_layer(dataclasses.replace(cfg, rl_slices=4))
    assert sliced.attrs["outcome"] == "static"
    one = prepare_layer(PrepareConfig(prep="RL", alpha=0.0, n_grains=200, seed=3))
    two = prepare_layer(PrepareConfig(prep="RL", alpha=0.0, n_grains=200, seed=3, rl_slices=2))
    np.testing.assert_array_equal(one["radius"].values, two["radius"].values)
    np.testing.assert_array_equal(one["fixed"].values, two["fixed"].values)
    assert one.attrs["outcome"] == two.attrs["outcome"] == "static"
    # the second slice starts above the first one's deposit: its grains fall less far, so
    # the two layers differ (not the same run relabelled)
    assert not np.array_equal(one["y"].values, two["y"].values)


def test_a_falling_layer_is_no_runaway_flow():
    """landed_or_raise: the same overlap failure at the same downhill speed is a runaway
    flow when the layer moves along the slope, and raised when it still falls."""
    from incline.dem.engine import ERR_OVERLAP, SimulationError
    from incline.prepare.rain import landed_or_raise, still_falling
    from incline.prepare.settle import RUNAWAY_VX
    sim = simulation_from_layer(prepare_layer(PrepareConfig(prep="RL", alpha=0.0, n_grains=N,
                                                            seed=1)))
    mob = sim.fixed == 0
    overlap = SimulationError("overlap", ERR_OVERLAP)
    sim.vx[mob] = 2.0 * RUNAWAY_VX
    sim.vy[mob] = -3.0 * RUNAWAY_VX                # falling faster than it slides
    assert still_falling(sim)
    with pytest.raises(SimulationError, match="still falls"):
        landed_or_raise(sim, overlap, {})
    sim.vy[mob] = 0.0                              # sliding along the slope
    info = {}
    assert not still_falling(sim) and landed_or_raise(sim, overlap, info) == "flowing"
    assert info["runaway_vx"] == pytest.approx(2.0 * RUNAWAY_VX)


def test_gg_whole_deposit_relaxation_balances_every_grain():
    """The periodic whole-deposit relaxation of the fast GG scheme (gg_global_rows) leaves
    every grain of the deposit balanced to the drop criterion (net force incl. weight
    below gg_force_tol m g): three grains placed at rest in a column, none relaxed, are
    out of balance before and in balance after."""
    from incline.dem.deposit import Deposit
    from incline.prepare import grain_by_grain as GG
    from incline.prepare.box import grain_masses, substrate_and_sizes
    cfg = PrepareConfig(prep="GG", alpha=10.0, n_grains=N, seed=3, gg_global_rows=0.0)
    rng = np.random.default_rng(cfg.seed)
    L, (xs, ys, rs, ms), d = substrate_and_sizes(cfg, rng)
    store = Deposit(xs, ys, rs, ms, np.ones(len(xs)), L, capacity=3)
    x0 = 0.5 * L
    m = grain_masses(cfg, d)
    for k in range(3):
        r = 0.5 * d[k]
        y = GG.drop_height(x0, r, store.x[:store.n], store.y[:store.n], store.radius[:store.n], L)
        store.add(x0 + 0.01 * k, y + cfg.gg_gap, r, m[k])
    crit = GG.drop_criterion(cfg)

    def worst_imbalance():
        sim = store.simulation(cfg.model(), cfg.alpha)
        mob = sim.fixed == 0
        fx, fy, tq = sim.pair_force_check()
        gx, gy = sim.gravity
        w = sim.mass[mob]
        return float(np.max(np.hypot(fx[mob] + w * gx, fy[mob] + w * gy) / w))

    assert worst_imbalance() > 0.5            # grains placed at rest, not yet in contact
    t, steps, wall, settled = GG.relax_whole(store, cfg, crit)
    assert settled and steps > 0 and t < cfg.gg_max_drop_time
    assert worst_imbalance() < cfg.gg_force_tol


def test_gg_whole_deposit_relaxations_are_counted():
    from incline.prepare.grain_by_grain import CHUNK
    ds = prepare_layer(PrepareConfig(prep="GG", alpha=0.0, n_grains=N, seed=5))
    L = ds.attrs["L"]
    every = max(1, round(0.25 * L / float(np.mean(2 * ds.radius.values[ds.fixed.values == 0]))))
    assert ds.attrs["info_global_relaxations"] == (N - 1) // every
    # the records of each relaxation (read only: the layer is the same without them)
    drop, settled = ds.gg_relax_drop.values, ds.gg_relax_settled.values
    assert len(drop) == ds.attrs["info_global_relaxations"]
    np.testing.assert_array_equal(drop, every * np.arange(1, len(drop) + 1) - 1)
    assert settled.all()                   # at alpha 0 every relaxation meets the criterion
    i, t = ds.gg_relax_i.values, ds.gg_relax_t.values
    for r in range(len(drop)):             # CHUNK-step samples, the last at the relaxation's end
        tr = t[i == r]
        assert tr.size >= 1 and tr[-1] == pytest.approx(float(ds.gg_relax_time.values[r]), rel=1e-12)
        gaps = np.diff(np.r_[0.0, tr])     # CHUNK steps each, the last cut where it settled
        np.testing.assert_allclose(gaps[:-1], CHUNK * ds.attrs["dt"], rtol=1e-9)
        assert 0 < gaps[-1] <= CHUNK * ds.attrs["dt"] * (1 + 1e-9)
    assert np.all(ds.gg_relax_ke.values >= 0)
    off = prepare_layer(PrepareConfig(prep="GG", alpha=0.0, n_grains=N, seed=5, flow_detect="off"))
    assert not [v for v in off.data_vars if v.startswith("gg_relax")]
    np.testing.assert_array_equal(off.x.values, ds.x.values)


def test_prepare_uses_only_the_engine_public_api():
    """prepare/ imports no private module or name of incline.dem, reads no private
    attribute of another object (``x._y`` with x not self), and sets no attribute nor
    array element of an object it does not own (no ``sim.xi = ...``, ``sim.xi[k] = ...``)."""
    import ast
    from pathlib import Path

    import incline.prepare
    root = Path(incline.prepare.__file__).parent
    bad = []
    for path in sorted(root.glob("*.py")):
        tree = ast.parse(path.read_text(), str(path))
        for node in ast.walk(tree):
            where = f"{path.name}:{getattr(node, 'lineno', '?')}"
            private = lambda name: name.startswith("_") and not name.startswith("__")
            if isinstance(node, ast.ImportFrom):
                mod = node.module or ""
                if any(private(p) for p in mod.split(".")):
                    bad.append(f"{where}: from {mod} import")
                if "dem" in mod.split("."):
                    bad += [f"{where}: imports {a.name}" for a in node.names if private(a.name)]
            elif isinstance(node, ast.Import):
                bad += [f"{where}: import {a.name}" for a in node.names
                        if any(private(p) for p in a.name.split("."))]
            elif isinstance(node, ast.Attribute):
                base = node.value
                own = isinstance(base, ast.Name) and base.id in ("self", "cls")
                if private(node.attr) and not own:
                    bad.append(f"{where}: reads {ast.unparse(node)}")
            if isinstance(node, (ast.Assign, ast.AugAssign, ast.AnnAssign)):
                for t in (node.targets if isinstance(node, ast.Assign) else [node.target]):
                    for e in (t.elts if isinstance(t, ast.Tuple) else [t]):
                        while isinstance(e, ast.Subscript):
                            e = e.value
                        if isinstance(e, ast.Attribute) and not (
                                isinstance(e.value, ast.Name) and e.value.id == "self"):
                            bad.append(f"{where}: sets {ast.unparse(t)}")
    assert bad == [], bad
    assert "_kernels" not in "".join(p.read_text() for p in root.glob("*.py"))
