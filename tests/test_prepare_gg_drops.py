"""GG drops: the local region's validity (issue 19, the crash of a weakly damped GG run)."""
import numpy as np
import pytest

from incline.dem._kernels import equilibrium_measures
from incline.dem.deposit import Deposit
from incline.prepare import grain_by_grain as GG
from incline.prepare.settings import PrepareConfig


def _flying_grain_deposit(cfg):
    """A flat row of fixed unit discs, the dropped grain g resting on it, a grain b of g's
    region (3.6 <d> from g) flying at 6 sqrt(g <d>) towards a fixed disc c left out of the
    region (7.7 <d> from g), placed where b's free flight takes it after one chunk of the
    region (GG.CHUNK steps): the situation of a weakly damped drop whose grain outruns the
    region's end test. Returns (deposit, g, b, c)."""
    L = 20.0
    xs = np.arange(0.5, L, 1.0)
    n0 = len(xs)
    dep = Deposit(xs, np.zeros(n0), np.full(n0, 0.5), np.ones(n0), np.ones(n0), L, capacity=3)
    t = GG.CHUNK * cfg.model().dt
    xb, yb, vb = 8.3, 2.5, 6.0
    c = dep.add(xb + vb * t, yb - 0.5 * t * t, 0.5, 1.0)
    dep.fixed[c] = 1
    g = dep.add(5.0, np.sqrt(0.75) + cfg.gg_gap, 0.5, 1.0)
    b = dep.add(xb, yb, 0.5, 1.0)
    dep.vx[b] = vb
    return dep, g, b, c


def test_a_fast_grain_never_ends_a_drop_inside_a_grain_left_out_of_its_region():
    """Before the fix the drop region ran a whole chunk, b crossed the region's shell and
    ended inside c, which it never felt (c was left out): the deposit then held two grains
    overlapping by a whole radius, and the next simulation of them failed at step 0. Now
    the region is simulated again with its end test more often: b stops short of c."""
    cfg = PrepareConfig(prep="GG", alpha=0.0, n_grains=100, gg_gamma=0.001)
    dep, g, b, c = _flying_grain_deposit(cfg)
    idx, hold = dep.region(g, cfg.gg_active_radius, cfg.gg_shell)
    assert b in idx[~hold] and c not in idx      # b moves with the region, c is left out
    stats = {k: 0 for k in GG.COUNTERS}
    settled, t_drop, steps = GG._relax_drop(dep, g, cfg, GG.drop_criterion(cfg), stats)
    assert settled and stats["drop_replays"] >= 1
    n = dep.n
    dx = dep.x[:n, None] - dep.x[None, :n]
    dx -= dep.L * np.rint(dx / dep.L)
    gap = np.hypot(dx, dep.y[:n, None] - dep.y[None, :n]) - (dep.radius[:n, None] + dep.radius[None, :n])
    np.fill_diagonal(gap, np.inf)
    # no two grains closer than a contact's elastic overlap under a few weights (kn = 1000)
    assert gap.min() > -0.01, gap.min()
    assert gap[b, c] > 0.0
    dep.simulation(cfg.model(), cfg.alpha)      # the whole deposit is a valid packing


def test_region_chunk_in_pieces_takes_the_steps_of_one_chunk():
    """A region's chunk run in pieces (the replay) carries the static criterion's count, so
    it takes bit for bit the steps of one run of GG.CHUNK steps and settles at the same step
    (a grain dropped on a flat row)."""
    cfg = PrepareConfig(prep="GG", alpha=0.0, n_grains=100)
    dep, g, b, c = _flying_grain_deposit(cfg)
    idx = np.array([k for k in range(dep.n) if k not in (b, c)])
    crit = GG.drop_criterion(cfg)
    whole, parts = (dep.simulation(cfg.model(), 0.0, idx) for _ in range(2))
    for sim, piece in ((whole, GG.CHUNK), (parts, 7)):
        while GG._region_chunk(sim, cfg.gg_gamma, crit, GG.CHUNK, piece, lambda: False) != "static":
            assert sim.step < 20 * GG.CHUNK
    assert parts.step == whole.step and whole.step % GG.CHUNK != 0
    for a in ("x", "y", "vx", "vy", "w"):
        np.testing.assert_array_equal(getattr(whole, a), getattr(parts, a))


def test_chunk_holds_the_drop_criterion_at_every_stiffness():
    """chunk_steps: CHUNK at the default kn (the GG layers of the scheme before the rule,
    bit for bit), and at kn = 1e4 and 1e5 (where the hold of gg_hold_time is longer than
    CHUNK steps) at least twice the hold, so that the criterion, counted from zero in each
    chunk, can hold within one."""
    for kn, plain in ((1e3, True), (1e4, False), (1e5, False)):
        cfg = PrepareConfig(prep="GG", alpha=0.0, n_grains=100, kn=kn)
        crit, dt = GG.drop_criterion(cfg), cfg.drop_model().dt
        hold = crit.hold_checks(dt) * crit.check_every
        assert (GG.chunk_steps(crit, dt) == GG.CHUNK) == plain
        assert GG.chunk_steps(crit, dt) >= 2 * hold and hold * dt >= cfg.gg_hold_time
        assert (hold > GG.CHUNK) == (not plain)


@pytest.mark.parametrize("kn", [1e3, 1e4])
def test_a_stiff_drop_settles_by_the_criterion_before_the_time_limit(kn):
    """A grain dropped on a flat row of fixed discs comes to rest under the drops' damping in
    a few time units at any stiffness: _relax_drop reports it settled well before
    gg_max_drop_time, and the deposit it leaves meets the drop criterion (force and torque
    on every grain < gg_force_tol of its weight). Before chunk_steps, at kn = 1e4 the hold
    (530 steps) never fitted in a chunk of 500 and every drop ran to gg_max_drop_time."""
    cfg = PrepareConfig(prep="GG", alpha=0.0, n_grains=100, kn=kn)
    L = 20.0
    xs = np.arange(0.5, L, 1.0)
    n0 = len(xs)
    dep = Deposit(xs, np.zeros(n0), np.full(n0, 0.5), np.ones(n0), np.ones(n0), L, capacity=1)
    g = dep.add(5.2, np.sqrt(1.0 - 0.3 ** 2) + cfg.gg_gap, 0.5, 1.0)   # off the crest
    stats = {k: 0 for k in GG.COUNTERS}
    crit = GG.drop_criterion(cfg)
    settled, t_drop, steps = GG._relax_drop(dep, g, cfg, crit, stats)
    assert settled and t_drop < 0.5 * cfg.gg_max_drop_time
    sim = dep.simulation(cfg.drop_model(), cfg.alpha)     # forces of the state it left
    fm, tm, ke = equilibrium_measures(sim.fx, sim.fy, sim.tq, sim.vx, sim.vy, sim.w, sim.mass,
                                      sim.inertia, sim.radius, sim.fixed, 1.0)
    assert fm < cfg.gg_force_tol and tm < cfg.gg_force_tol and ke < crit.ke_tol, (fm, tm, ke)
    # it rolled into the hollow between the discs at x = 4.5 and 5.5 (centre sqrt(3)/2 up)
    assert abs(dep.x[g] - 5.0) < 1e-3 and abs(dep.y[g] - np.sqrt(0.75)) < 1e-2


_REAL_REGION_CHUNK = GG._region_chunk


def _failing_region_chunk(monkeypatch, calls_before, downhill_vx):
    """GG._region_chunk that fails with an overlap at its call number ``calls_before`` + 1,
    the region's mobile grains then moving downhill at ``downhill_vx``."""
    from incline.dem.engine import ERR_OVERLAP, SimulationError
    real, calls = _REAL_REGION_CHUNK, []

    def chunk(sim, *args, **kw):
        calls.append(1)
        if len(calls) > calls_before:
            sim.vx[sim.fixed == 0] = downhill_vx
            raise SimulationError("overlap (test)", ERR_OVERLAP)
        return real(sim, *args, **kw)
    monkeypatch.setattr(GG, "_region_chunk", chunk)


def test_a_drop_that_runs_away_ends_the_layer_flowing(monkeypatch):
    """A drop region failing on an overlap while its grains slide downhill faster than
    RUNAWAY_VX is a runaway flow (settle.runaway's rule): the layer is flowing, the deposit as
    it stood; at rest, the same failure is raised."""
    import pytest

    from incline.dem.engine import SimulationError
    from incline.prepare import prepare_layer
    from incline.prepare.settle import RUNAWAY_VX
    cfg = PrepareConfig(prep="GG", alpha=5.0, n_grains=40, aspect=0.5, seed=1)
    _failing_region_chunk(monkeypatch, 300, 2.0 * RUNAWAY_VX)
    ds = prepare_layer(cfg)
    assert ds.attrs["outcome"] == "flowing"
    k = int(ds.attrs["info_runaway_drop"])
    assert 0 < k < cfg.n_grains - 1
    assert int((ds.fixed.values == 0).sum()) == k + 1      # the drops made, the failed one included
    assert ds.attrs["info_runaway_vx"] == pytest.approx(2.0 * RUNAWAY_VX)
    _failing_region_chunk(monkeypatch, 300, 0.0)
    with pytest.raises(SimulationError, match="overlap"):
        prepare_layer(cfg)


def _pocket_drop(cfg):
    """One grain dropped at rest 0.01 <d> above a row of fixed unit discs, 0.2 <d> off the
    top of one: it rolls off and comes to rest in the pocket between two discs. Returns
    (settled, simulated time, steps, final x, final y)."""
    L = 12.0
    xs = np.arange(0.5, L, 1.0)
    n0 = len(xs)
    dep = Deposit(xs, np.zeros(n0), np.full(n0, 0.5), np.ones(n0), np.ones(n0), L, capacity=1)
    x0 = 5.7
    y0 = GG.drop_height(x0, 0.5, xs, np.zeros(n0), np.full(n0, 0.5), L) + cfg.gg_gap
    g = dep.add(x0, y0, 0.5, 1.0)
    stats = {k: 0 for k in GG.COUNTERS}
    settled, t, steps = GG._relax_drop(dep, g, cfg, GG.drop_criterion(cfg), stats)
    return settled, t, steps, float(dep.x[g]), float(dep.y[g])


def test_gg_drop_time_step_changes_the_steps_not_the_rest_position():
    """gg_dt_over_tc gives the drops their own time step: a grain rolling into its pocket
    at twice the default step takes about half the steps, about the same simulated time,
    and rests where it rests at the default step (centred between the two discs it lies on,
    at the height the overlaps under its weight give); gg_dt_over_tc = dt_over_tc is the
    default, bit for bit; the final settle keeps dt_over_tc."""
    base = PrepareConfig(prep="GG", alpha=0.0, n_grains=100)
    fine = _pocket_drop(base)
    coarse = _pocket_drop(PrepareConfig(prep="GG", alpha=0.0, n_grains=100,
                                        gg_dt_over_tc=2 * base.dt_over_tc))
    same = _pocket_drop(PrepareConfig(prep="GG", alpha=0.0, n_grains=100,
                                      gg_dt_over_tc=base.dt_over_tc))
    assert same == fine
    assert fine[0] and coarse[0]
    assert coarse[2] == pytest.approx(fine[2] / 2, rel=0.15)
    assert coarse[1] == pytest.approx(fine[1], rel=0.15)
    # the pocket: between the discs at x = 5.5 and 6.5, resting on both
    assert fine[3] == pytest.approx(6.0, abs=1e-3) and coarse[3] == pytest.approx(6.0, abs=1e-3)
    assert coarse[4] == pytest.approx(fine[4], abs=1e-4)
    assert 0.85 < fine[4] < np.sqrt(0.75)       # sqrt(0.75): touching both, no overlap
    cfg = PrepareConfig(prep="GG", alpha=0.0, n_grains=100, gg_dt_over_tc=0.04)
    assert cfg.drop_model().dt == pytest.approx(2 * cfg.model().dt)
    assert PrepareConfig(prep="GG").drop_model() == PrepareConfig(prep="GG").model()


def test_gg_layer_with_a_longer_drop_step_is_a_static_balanced_layer():
    """A GG layer whose drops run at tc/12.5 (gg_dt_over_tc 0.08, four times today's step)
    still ends in a layer that passes the release check at the default step: static, the
    layer's recorded dt that of dt_over_tc, no grain moving once released."""
    from incline.prepare import prepare_layer
    cfg = PrepareConfig(prep="GG", alpha=10.0, n_grains=200, aspect=0.5, seed=1, gg_dt_over_tc=0.08)
    ds = prepare_layer(cfg)
    assert ds.attrs["outcome"] == "static"
    assert ds.attrs["dt"] == pytest.approx(cfg.model().dt)
    assert ds.attrs["info_release_ke_max"] < 1e-6
    assert ds.attrs["info_release_disp"] < 1e-3
