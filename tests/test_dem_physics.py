"""DEM kernels against analytic and conserved quantities (issue 2)."""
import math

import numpy as np
import pytest

from dem_helpers import naive_pairs, rain_layer
from incline.dem import _kernels as K
from incline.dem.engine import Simulation, SimulationError, StaticCriterion
from incline.dem.params import ContactModel, clamped_collision


def collide(dt_over_tc, v0=0.5, e=0.5):
    m = ContactModel(dt_over_tc=dt_over_tc, restitution=e)
    sim = Simulation([10.0, 11.0 + 1e-12], [50.0, 50.0], [0.5, 0.5], [1.0, 1.0], [0, 0], 40.0, m, 0.0,
                     vx=[v0, -v0], y_lo=-1e9)
    t_on = t_off = None
    while t_off is None:
        sim.run(1)
        fn = sim.pfn.max()
        if fn > 0 and t_on is None:
            t_on = sim.time - sim.dt
        if t_on is not None and fn == 0:
            t_off = sim.time - sim.dt
    return (sim.vx[1] - sim.vx[0]) / (2 * v0), t_off - t_on, m


def test_clamped_model_is_exact_at_zero_damping():
    e, tc = clamped_collision(0.0, kn=1000.0, m_eff=0.5)
    assert e == pytest.approx(1.0, abs=1e-12)
    assert tc == pytest.approx(math.pi / math.sqrt(2000.0), rel=1e-12)


def test_head_on_collision_restitution_and_contact_time():
    # velocity Verlet with a velocity-dependent force is first order in the damping term:
    # the restitution error is O(dt/t_c) and must halve when dt halves.
    e1, tc1, m1 = collide(1 / 50)
    e2, tc2, m2 = collide(1 / 100)
    assert abs(e1 - 0.5) < 0.5 * m1.dt_over_tc
    assert abs(e2 - 0.5) < 0.55 * abs(e1 - 0.5)
    # the contact time is resolved to within about one step
    assert abs(tc1 - m1.t_c) <= 1.5 * m1.dt
    assert abs(tc2 - m2.t_c) <= 1.5 * m2.dt


def _energy(s):
    c = s.contacts()
    mob = s.fixed == 0
    gx, gy = s.gravity
    pot = -np.sum(s.mass[mob] * (gx * s.unwrapped_x()[mob] + gy * s.y[mob]))
    return s.kinetic_energy() + pot + 0.5 * s.model.kn * np.sum(c["delta"] ** 2)


def _energy_dev(dt_over_tc, steps):
    m = ContactModel(restitution=1.0, mu=0.0, dt_over_tc=dt_over_tc)
    sim = rain_layer(n=40, L=12.0, seed=3, model=m)
    rng = np.random.default_rng(0)
    mob = sim.fixed == 0
    sim.vx[mob] = rng.normal(0, 1, mob.sum())
    sim.vy[mob] = rng.normal(0, 1, mob.sum())
    e0 = _energy(sim)
    dev = 0.0
    for _ in range(100):
        sim.run(steps // 100)
        dev = max(dev, abs(_energy(sim) - e0) / e0)
    return dev


def test_energy_conserved_without_damping_and_friction():
    # 10^5 steps of a gas of bouncing grains over a substrate; the symplectic scheme keeps
    # the error bounded at O((dt omega)^2) ~ 4e-3 of a collision's energy: measured 5e-4.
    dev = _energy_dev(1 / 50, 100_000)
    assert dev < 1e-3
    # second order: halving dt (over the same simulated time) cuts the error by > 3x
    assert _energy_dev(1 / 100, 200_000) < dev / 3


def test_momentum_along_x_conserved_in_a_free_periodic_system():
    m = ContactModel()  # damping and friction on
    rng = np.random.default_rng(5)
    n = 120
    L = 15.0
    d = rng.uniform(0.8, 1.2, n)
    x = (np.arange(n) % 12 + 0.5) * L / 12
    y = 10 + (np.arange(n) // 12) * 1.25
    sim = Simulation(x, y, d / 2, d ** 2, np.zeros(n), L, m, 0.0, vx=rng.normal(0, 2, n),
                     vy=rng.normal(0, 2, n), w=rng.normal(0, 2, n), y_lo=-1e9, y_hi=1e9)
    p0 = np.sum(sim.mass * sim.vx)
    vx0 = sim.vx.copy()
    sim.run(5000)
    # the grains collided (gravity acts along y only: vx changes only in collisions)
    assert np.max(np.abs(sim.vx - vx0)) > 0.5
    assert abs(np.sum(sim.mass * sim.vx) - p0) < 1e-12 * np.sum(sim.mass * np.abs(sim.vx))


def _rolling_acceleration(alpha, mu=0.5, spacing=0.02):
    m = ContactModel(mu=mu)
    L = 30.0
    xw = np.arange(0, L, spacing)
    nw = len(xw)
    x = np.r_[xw, 5.0]
    y = np.r_[np.zeros(nw), 0.5 + 0.5 - 1e-3]
    sim = Simulation(x, y, np.full(nw + 1, 0.5), np.ones(nw + 1), np.r_[np.ones(nw), 0], L, m, alpha)
    sim.run(2000)  # load the contact springs
    t0 = sim.time
    ts, xs = [], []
    for _ in range(30):
        sim.run(80)
        ts.append(sim.time - t0)
        xs.append(sim.unwrapped_x()[-1])
    a = 2 * np.polyfit(ts, xs, 2)[0]
    return a / math.sin(math.radians(alpha)), -sim.w[-1] * 0.5 / sim.vx[-1]


@pytest.mark.parametrize("alpha", [10.0, 30.0])
def test_disc_rolls_without_slipping_below_3mu(alpha):
    # tan(alpha) < 3 mu: rolling, a = 2/3 g sin(alpha). The "wall" is a dense row of fixed
    # discs (spacing 0.02, bumps of 1e-4 <d>); its bumps cost a little rolling resistance
    # (measured 3.5 % at 10 deg, 1.5 % at 30 deg) - within 5 %.
    ratio, roll = _rolling_acceleration(alpha)
    assert ratio == pytest.approx(2 / 3, rel=0.05)
    assert roll > 0.97


def test_disc_slips_above_3mu():
    alpha = 65.0  # tan 65 = 2.14 > 1.5
    ratio, roll = _rolling_acceleration(alpha)
    expected = 1 - 0.5 / math.tan(math.radians(alpha))
    assert ratio == pytest.approx(expected, rel=0.02)
    assert roll < 0.8


def test_neighbour_list_matches_brute_force_including_near_contacts():
    rng = np.random.default_rng(11)
    for trial in range(5):
        n, L = 300, 17.3
        x = rng.uniform(0, L, n)
        y = rng.uniform(0, 12, n)
        r = rng.uniform(0.4, 0.6, n)
        fixed = (rng.random(n) < 0.1).astype(np.uint8)
        # make some pairs barely touching / barely apart, across the periodic boundary
        for k in range(0, 40, 2):
            x[k + 1] = (x[k] + r[k] + r[k + 1] + 0.25 * (1 if k % 4 else -1) * 1e-12 - 0.0) % L
            y[k + 1] = y[k]
        x[40], y[40], x[41], y[41] = 0.05, 3.0, L - 0.05 - r[40] - r[41] + 0.1 + 0.05, 3.0
        skin = 0.25
        pi, pj = K.build_pairs(x, y, r, fixed, L, skin)
        got = set(zip(pi.tolist(), pj.tolist()))
        assert got == naive_pairs(x, y, r, fixed, L, skin)
        assert np.all(np.diff(pi * n + pj) > 0)  # sorted, no duplicates


def test_history_carried_across_rebuilds():
    old_i = np.array([0, 0, 1, 3]); old_j = np.array([1, 4, 2, 5]); xi = np.array([1.0, 2.0, 3.0, 4.0])
    new_i = np.array([0, 1, 2, 3]); new_j = np.array([4, 2, 3, 5])
    np.testing.assert_array_equal(K.carry_history(old_i, old_j, xi, new_i, new_j), [2.0, 3.0, 0.0, 4.0])


def test_static_packing_balance_coulomb_and_substrate_load():
    sim = rain_layer(n=150, L=20.0, seed=2, alpha=10.0)
    sim.run(3000)
    crit = StaticCriterion(force_tol=1e-5, ke_tol=1e-10)
    assert sim.run_to_static(200.0, gamma=2.0, criterion=crit) == "static"
    mob = sim.fixed == 0
    fx, fy, tq = sim.pair_force_check()
    gx, gy = sim.gravity
    wgt = sim.mass[mob]
    assert np.max(np.hypot(fx[mob] + wgt * gx, fy[mob] + wgt * gy) / wgt) < 1e-5
    assert np.max(np.abs(tq[mob]) / (wgt * sim.radius[mob])) < 1e-5
    c = sim.contacts()
    assert np.all(np.abs(c["ft"]) <= sim.model.mu * c["fn"] * (1 + 1e-12))
    # the substrate carries the whole weight: sum of contact forces on fixed grains
    W = wgt.sum()
    sub = ~mob
    assert fx[sub].sum() == pytest.approx(W * gx, abs=1e-5 * W)
    assert fy[sub].sum() == pytest.approx(W * gy, abs=1e-5 * W)


def test_shift_along_x_invariance():
    a = rain_layer(n=80, L=14.0, seed=4)
    b = rain_layer(n=80, L=14.0, seed=4)
    b.x[:] = np.mod(b.x + 5.3, b.L)
    b.refresh()
    a.run(1500); b.run(1500)
    dx = np.mod(b.x - a.x - 5.3 + 7.0, 14.0) - 7.0
    assert np.max(np.abs(dx)) < 1e-9
    assert np.max(np.abs(b.y - a.y)) < 1e-9


def test_loud_failures_name_step_and_grains():
    m = ContactModel()
    with pytest.raises(SimulationError, match=r"step 0: overlap of grains 0 and 1"):
        Simulation([1.0, 1.2], [5.0, 5.0], [0.5, 0.5], [1.0, 1.0], [0, 0], 10.0, m, 0.0)
    sim = Simulation([1.0, 1.9], [5.0, 5.0], [0.5, 0.5], [1.0, 1.0], [0, 0], 10.0, m, 0.0,
                     vx=[30.0, -30.0])
    with pytest.raises(SimulationError, match=r"step \d+: overlap of grains 0 and 1"):
        sim.run(100)
    sim = Simulation([1.0], [5.0], [0.5], [1.0], [0], 10.0, m, 0.0, y_lo=4.9)
    with pytest.raises(SimulationError, match=r"grain 0 left the box"):
        sim.run(1000)
    sim = Simulation([1.0], [5.0], [0.5], [1.0], [0], 10.0, m, 0.0, vx=[np.inf])
    with pytest.raises(SimulationError, match="non-finite"):
        sim.run(2)
    with pytest.raises(ValueError, match="time step"):
        Simulation([1.0], [5.0], [0.5], [1e-3], [0], 10.0, m, 0.0)
    with pytest.raises(ValueError, match="restitution"):
        ContactModel(restitution=1.5)


def test_one_thread_fused_kernel_is_bit_identical_to_the_parallel_one():
    import numba
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("numba has a single thread here: nothing to compare")
    runs = []
    for threads in (1, 2):
        sim = rain_layer(n=200, L=20.0, seed=8, alpha=12.0)
        sim.serial_below = 0          # let the 2-thread run use the parallel kernels
        nt = numba.get_num_threads()
        numba.set_num_threads(threads)
        try:
            sim.run(3000)
        finally:
            numba.set_num_threads(nt)
        runs.append(sim)
    a, b = runs
    for k in ("x", "y", "vx", "vy", "w", "fx", "fy", "tq", "xi"):
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k))
