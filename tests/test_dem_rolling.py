"""Rolling resistance of the contact law (issue 19 item 5; docs/dem.md "Rolling resistance").

Law (incline.dem.params): rolling velocity v_r = R_eff (w_j - w_i), rolling displacement r
advanced by v_r dt, f_r = -kr r capped at mu_r f_n, moment M = R_eff f_r (+M on j, -M on
i), so |M| <= mu_r R_eff f_n. The LAMMPS cross-check is in test_dem_lammps.py.

A disc of radius R on a flat bed (a dense row of fixed discs of the same radius, spacing
0.004 <d>: bumps of 4e-6 <d>) has R_eff = R / 2 at every contact. With every contact at
its rolling limit, the moments sum to mu_r R_eff N (N = m g cos alpha, the normal load),
and rolling without slipping (a disc: I = m R^2 / 2) gives from the energy balance
    (3/2) m a = m g sin alpha - mu_r (R_eff / R) m g cos alpha,
so the disc holds below tan alpha_c = mu_r R_eff / R = mu_r / 2 and, on a level bed,
decelerates at (2/3) mu_r (R_eff / R) g and stops after v0^2 / (2 |a|).
"""
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from incline.dem.engine import Simulation
from incline.dem.params import ContactModel
from incline.errors import InputError

sys.path.insert(0, str(Path(__file__).parent))
from dem_helpers import rain_layer  # noqa: E402

DATA = Path(__file__).parent / "data"
SPACING = 0.004


def _disc_on_bed(mu_r, alpha=0.0, L=6.0):
    """A disc (R = 0.5, m = 1) resting on the bed, its springs loaded (2000 steps level).
    The bed is periodic: L = 6 (1500 bed discs) rolls the disc as a longer one would, and
    keeps the system under the engine's parallel threshold (faster on a busy machine)."""
    xw = np.arange(0, L, SPACING)
    nw = len(xw)
    sim = Simulation(np.r_[xw, 5.0], np.r_[np.zeros(nw), 1.0 - 1e-3], np.full(nw + 1, 0.5),
                     np.ones(nw + 1), np.r_[np.ones(nw), 0], L,
                     ContactModel(rolling_friction=mu_r), 0.0)
    sim.run(2000)
    sim.set_alpha(alpha)
    return sim


def _roll_out(mu_r, v0=0.3):
    """Launch the disc rolling at v0 on the level bed; (deceleration while v > 0.05,
    distance to the stop, time of the stop, the stopped disc)."""
    sim = _disc_on_bed(mu_r)
    sim.vx[-1] = v0
    sim.w[-1] = -v0 / 0.5
    t0, x0 = sim.time, sim.unwrapped_x()[-1]
    ts, vs = [], []
    while sim.vx[-1] > 1e-3 and sim.time - t0 < 40.0:
        sim.run(50)
        ts.append(sim.time - t0)
        vs.append(sim.vx[-1])
    ts, vs = np.array(ts), np.array(vs)
    fast = vs > 0.05
    a = np.polyfit(ts[fast], vs[fast], 1)[0]
    return a, sim.unwrapped_x()[-1] - x0, sim.time - t0, sim


def test_rolling_disc_decelerates_and_stops_as_the_limit_moment_predicts():
    mu_r = 0.1
    a_roll = -(2.0 / 3.0) * mu_r * 0.5          # R_eff / R = 1/2, g = 1
    # the bed's own loss (its bumps; normal damping), measured without rolling resistance:
    # about 7 % of a_roll here; the prediction adds it
    a_bed, dist0, _, _ = _roll_out(0.0)
    assert a_bed < 0 and abs(a_bed) < 0.1 * abs(a_roll) and dist0 > 5.0
    a, dist, t_stop, sim = _roll_out(mu_r)
    assert a == pytest.approx(a_bed + a_roll, rel=0.02)
    assert dist == pytest.approx(0.3 ** 2 / (2 * abs(a_bed + a_roll)), rel=0.05)
    assert t_stop == pytest.approx(0.3 / abs(a_bed + a_roll), rel=0.05)
    # and it stays stopped: the rolling springs hold it (level bed, no drift)
    x1 = sim.unwrapped_x()[-1]
    sim.run(3000)
    assert abs(sim.unwrapped_x()[-1] - x1) < 1e-3 and abs(sim.w[-1]) < 1e-3
    c = sim.contacts()
    assert np.all(np.abs(c["mr"]) <= mu_r * 0.25 * c["fn"] * (1 + 1e-12))


@pytest.mark.parametrize("frac", [0.9, 1.1, 1.3])
def test_disc_on_an_incline_holds_below_the_rolling_limit_angle_and_rolls_above(frac):
    mu_r = 0.2
    alpha = frac * math.degrees(math.atan(mu_r / 2))   # tan alpha_c = mu_r R_eff / R
    sim = _disc_on_bed(mu_r, alpha)
    t0, x0 = sim.time, sim.unwrapped_x()[-1]
    ts, xs = [], []
    for _ in range(60):
        sim.run(100)
        ts.append(sim.time - t0)
        xs.append(sim.unwrapped_x()[-1] - x0)
    a = 2 * np.polyfit(ts, xs, 2)[0]
    al = math.radians(alpha)
    predicted = (2.0 / 3.0) * (math.sin(al) - 0.5 * mu_r * math.cos(al))
    if frac < 1:
        # holds: it creeps only while its rolling springs load (r ~ mu_r fn / kr ~ 1e-4)
        assert abs(xs[-1]) < 2e-3 and abs(sim.vx[-1]) < 1e-3
        assert abs(a) < 1e-2 * abs(predicted)
    else:
        # rolls, at the acceleration the limit moment leaves (bed loss: a few %)
        assert xs[-1] > 0.1
        assert a == pytest.approx(predicted, rel=0.06)
        roll = -sim.w[-1] * 0.5 / sim.vx[-1]
        assert roll > 0.97
    # without rolling resistance the same disc rolls at any of these angles
    if frac == 0.9:
        free = _disc_on_bed(0.0, alpha)
        x0 = free.unwrapped_x()[-1]
        free.run(6000)
        assert free.unwrapped_x()[-1] - x0 > 0.1


def _mechanical_energy(sim):
    """Kinetic + gravitational + normal, tangential and rolling spring energies, <m> g <d>."""
    mob = sim.fixed == 0
    gx, gy = sim.gravity
    ke = (0.5 * np.sum(sim.mass[mob] * (sim.vx[mob] ** 2 + sim.vy[mob] ** 2))
          + 0.5 * np.sum(sim.inertia[mob] * sim.w[mob] ** 2))
    pe = -np.sum(sim.mass[mob] * (gx * sim.unwrapped_x()[mob] + gy * sim.y[mob]))
    c = sim.contacts()
    m = sim.model
    el = 0.5 * (m.kn * np.sum(c["delta"] ** 2) + m.kt * np.sum(c["xi"] ** 2)
                + m.kr * np.sum(c.get("xr", np.zeros(1)) ** 2))
    return ke + pe + el


@pytest.mark.parametrize("alpha", [0.0, 12.0])
def test_energy_is_never_created(alpha):
    # a small pile raining onto the substrate and settling (contact damping only): the
    # total mechanical energy, springs included, never rises between samples (measured:
    # rises of at most 2e-13 on 200, the round-off of the sums; the tolerance is 1e-10
    # relative). Every regime is met: impacts, sliding, rolling at the limit, rolling
    # springs holding.
    sim = rain_layer(n=40, L=10.0, seed=3, alpha=alpha, model=ContactModel(rolling_friction=0.1))
    E = []
    limit_seen = 0
    for _ in range(150):
        sim.run(100)
        E.append(_mechanical_energy(sim))
        c = sim.contacts()
        reff = sim.radius[c["i"]] * sim.radius[c["j"]] / (sim.radius[c["i"]] + sim.radius[c["j"]])
        limit_seen += int(np.sum(np.abs(c["mr"]) >= 0.1 * reff * c["fn"] * (1 - 1e-12)))
    E = np.array(E)
    assert np.max(np.diff(E)) <= 1e-10 * abs(E[0])
    assert E[0] - E[-1] > 10.0           # energy was dissipated (the run is not trivial)
    assert limit_seen > 50


def test_rolling_resistance_off_is_bit_for_bit_the_model_without_it():
    # reference made with main's code before rolling resistance existed (tests/data, 6 KB):
    # the same run with the default model (mu_r = 0) gives the same bits
    ref = np.load(DATA / "dem_rolling_off_reference.npz")
    sim = rain_layer(n=40, L=10.0, seed=3, alpha=12.0)
    assert sim.model.rolling_friction == 0.0 and not sim.rolling
    sim.run(4000)
    for k in ref.files:
        np.testing.assert_array_equal(getattr(sim, k), ref[k], err_msg=k)
    assert "mr" not in sim.contacts() and np.all(sim.xr == 0.0)


def test_rolling_history_carried_across_rebuilds_restarts_and_copies():
    # the rolling displacement is history like xi: kept by list rebuilds, subset/with_grains
    # and a state file; a run restarted from the state file continues bit for bit
    from incline.dem.state import simulation_from_state, state_dataset
    sim = rain_layer(n=40, L=10.0, seed=3, alpha=12.0, model=ContactModel(rolling_friction=0.1))
    sim.run(4000)
    assert sim.n_rebuilds > 0 and np.count_nonzero(sim.xr) > 10
    np.testing.assert_array_equal(sim.subset(np.ones(sim.n, bool)).xr, sim.xr)
    grown = sim.with_grains([5.0], [float(sim.y.max()) + 20.0], [0.5], [1.0])  # far above
    np.testing.assert_array_equal(grown.pi, sim.pi)
    np.testing.assert_array_equal(grown.xr, sim.xr)
    restored = simulation_from_state(state_dataset(sim))
    np.testing.assert_array_equal(restored.xr, sim.xr)
    sim.run(500)
    restored.run(500)
    for k in ("x", "y", "w", "xi", "xr", "tq"):
        np.testing.assert_array_equal(getattr(restored, k), getattr(sim, k))
    # the net torque is the contacts' tangential torques plus the rolling moments
    fx, fy, tq = sim.pair_force_check()
    mob = sim.fixed == 0
    np.testing.assert_allclose(tq[mob], sim.tq[mob], atol=1e-12)


def test_rolling_friction_input_range():
    with pytest.raises(ValueError, match="rolling_friction"):
        ContactModel(rolling_friction=-0.1)
    with pytest.raises(ValueError, match="rolling_friction"):
        ContactModel(rolling_friction=1.5)
    with pytest.raises(InputError, match="kt_over_kn"):
        ContactModel(rolling_friction=0.1, kt_over_kn=0.0)
    assert ContactModel(rolling_friction=0.1).kr == ContactModel().kt


def test_fused_and_parallel_force_kernels_agree_bit_for_bit_with_rolling():
    # the one-thread fused kernel and pair_forces + accumulate (the parallel path) on the
    # same state, springs advanced: the same bits, rolling moments included
    from incline.dem import _kernels as K
    sim = rain_layer(n=40, L=10.0, seed=3, alpha=12.0, model=ContactModel(rolling_friction=0.1))
    sim.run(4000)
    m = sim.model
    gx, gy = sim.gravity
    out = []
    for fused in (True, False):
        xi, xr, pmr = sim.xi.copy(), sim.xr.copy(), np.zeros_like(sim.pmr)
        pft, pfn, pfx, pfy = (np.zeros_like(sim.pft) for _ in range(4))
        fx, fy, tq = (np.zeros(sim.n) for _ in range(3))
        bad = -np.ones(1, np.int64)
        args = (sim.x, sim.y, sim.vx, sim.vy, sim.w, sim.radius)
        if fused:
            K.pair_forces_scatter(*args, sim.mass, sim.pi, sim.pj, xi, sim.eta, pft, pfn, m.kn,
                                  m.kt, m.mu, sim.dt, sim.L, True, sim.max_overlap_frac, bad, gx,
                                  gy, sim.extfx, sim.extfy, fx, fy, tq, xr, pmr, m.kr,
                                  m.rolling_friction)
        else:
            K.pair_forces(*args, sim.pi, sim.pj, xi, sim.eta, pfx, pfy, pft, pfn, m.kn, m.kt,
                          m.mu, sim.dt, sim.L, True, sim.max_overlap_frac, bad, xr, pmr, m.kr,
                          m.rolling_friction)
            K.accumulate(sim.radius, sim.mass, sim.ptr, sim.pair, sim.sign, pfx, pfy, pft, gx,
                         gy, sim.extfx, sim.extfy, fx, fy, tq, pmr, m.rolling_friction)
        out.append((fx, fy, tq, xi, xr, pmr))
    assert np.count_nonzero(out[0][5]) > 10
    for a, b in zip(*out):
        np.testing.assert_array_equal(a, b)


def test_workflow_passes_rolling_friction_to_prepare_only_when_on():
    from incline.workflow import settings
    P = {"prepare_options": {}, "mu": 0.5, "kn": 1000.0, "rolling_friction": 0.0}
    off = settings.prepare_options(P, 200, 0.25, 1000.0)
    assert "rolling" not in off        # the commands (and outputs) of the model without it
    on = settings.prepare_options(dict(P, rolling_friction=0.05), 200, 0.25, 1000.0)
    assert "--rolling-friction 0.05" in on
    assert on.replace(" --rolling-friction 0.05", "") == off
    settings.check_prepare_options(dict(P, rolling_friction=0.05), "RL", 200, 0.25, 1000.0)
    with pytest.raises(ValueError, match="rolling_friction"):
        settings.check_prepare_options(dict(P, rolling_friction=2.0), "RL", 200, 0.25, 1000.0)


def test_gg_deposit_carries_the_rolling_history():
    # the GG protocol's deposit (sub-region simulations written back, checkpoint arrays):
    # the rolling displacements travel with the tangential springs
    from incline.dem.deposit import Deposit
    sim = rain_layer(n=40, L=10.0, seed=3, alpha=12.0, model=ContactModel(rolling_friction=0.1))
    sim.run(4000)
    dep = Deposit(sim.x, sim.y, sim.radius, sim.mass, sim.fixed, sim.L, y_lo=sim.y_lo)
    dep.write_back(sim)
    back = dep.simulation(sim.model, sim.alpha)
    np.testing.assert_array_equal(back.xr, sim.xr)
    np.testing.assert_array_equal(back.xi, sim.xi)
    arr = dep.arrays()
    assert "spring_xr" in arr
    other = Deposit(sim.x[:1], sim.y[:1], sim.radius[:1], sim.mass[:1], sim.fixed[:1], sim.L)
    other.restore(arr)
    np.testing.assert_array_equal(other.simulation(sim.model, sim.alpha).xr, sim.xr)
    # without rolling resistance the checkpoint arrays are as before (no spring_xr)
    plain = rain_layer(n=40, L=10.0, seed=3, alpha=12.0)
    plain.run(500)
    d0 = Deposit(plain.x, plain.y, plain.radius, plain.mass, plain.fixed, plain.L)
    d0.write_back(plain)
    assert "spring_xr" not in d0.arrays()
