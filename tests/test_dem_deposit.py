"""The engine's public operations used by the protocols: restoring springs, adding and
removing grains, simulating a sub-region of a deposit (issue 14)."""
import math

import numpy as np
from dem_helpers import rain_layer
from incline.dem.deposit import Deposit
from incline.dem.engine import Simulation

FORCES = ("fx", "fy", "tq")


def _static_layer(alpha=10.0):
    """A settled layer on a slope (loaded tangential springs), velocities set to zero and
    forces recomputed so that they are purely elastic."""
    sim = rain_layer(n=120, L=15.0, seed=2, alpha=alpha)
    sim.run(2000)
    assert sim.run_to_static(200.0, gamma=2.0) == "static"
    sim.vx[:] = 0.0
    sim.vy[:] = 0.0
    sim.w[:] = 0.0
    sim.set_springs(*sim.springs())
    assert len(sim.springs()[0]) > sim.n     # a loaded contact network
    return sim


def _bare_copy(sim):
    return Simulation(sim.x, sim.y, sim.radius, sim.mass, sim.fixed, sim.L, sim.model, sim.alpha,
                      skin=sim.skin)


def test_restored_springs_give_back_the_forces_bit_for_bit():
    sim = _static_layer()
    fresh = _bare_copy(sim)
    mob = sim.fixed == 0
    # without the springs the layer is out of balance: the comparison below is not vacuous
    assert np.max(np.abs(fresh.fx - sim.fx)[mob]) > 1e-2
    i, j, xi = sim.springs()
    perm = np.random.default_rng(0).permutation(len(i))
    fresh.set_springs(j[perm], i[perm], xi[perm])       # any row order, either pair order
    for a, b in zip(fresh.springs(), sim.springs()):
        np.testing.assert_array_equal(a, b)
    for k in FORCES:
        np.testing.assert_array_equal(getattr(fresh, k), getattr(sim, k))
    fresh.set_springs([], [], [])                        # and removed again
    assert not fresh.xi.any()


def test_an_added_grain_falls_freely_and_removing_it_restores_the_layer():
    sim = _static_layer(alpha=10.0)
    top = float(np.max(sim.y + sim.radius))
    more = sim.with_grains([0.5 * sim.L], [top + 5.0], [0.5], [1.0])
    k = sim.n
    assert more.n == sim.n + 1 and more.fixed[k] == 0
    assert more.vx[k] == more.vy[k] == more.w[k] == 0.0
    for name in FORCES:                                  # the old grains feel no change
        np.testing.assert_array_equal(getattr(more, name)[:k], getattr(sim, name))
    np.testing.assert_array_equal(more.springs()[2], sim.springs()[2])
    back = more.subset(np.arange(more.n) < k)
    for name in ("x", "y", "vx", "vy", "w", "img") + FORCES:
        np.testing.assert_array_equal(getattr(back, name), getattr(sim, name))
    for a, b in zip(back.springs(), sim.springs()):
        np.testing.assert_array_equal(a, b)
    # the new grain falls freely along gravity g (sin alpha, -cos alpha): over t = 1
    # (it falls 0.5 <d>, far from the layer) v = g t and the drop is g t^2 / 2
    steps = int(round(1.0 / more.dt))
    t = steps * more.dt
    y0 = more.y[k]
    more.run(steps)
    a = math.radians(more.alpha)
    assert abs(more.vx[k] - math.sin(a) * t) < 1e-12
    assert abs(more.vy[k] + math.cos(a) * t) < 1e-12
    assert abs((y0 - more.y[k]) - 0.5 * math.cos(a) * t * t) < 1e-12


def _deposit_of(sim):
    dep = Deposit(sim.x, sim.y, sim.radius, sim.mass, sim.fixed, sim.L)
    dep.write_back(sim)                        # every spring touches a mobile grain
    return dep


def test_a_sub_region_gives_its_mobile_grains_the_forces_of_the_whole():
    sim = _static_layer()
    dep = _deposit_of(sim)
    np.testing.assert_array_equal(dep.spring_xi, sim.springs()[2])
    g = int(np.argmin(np.hypot(sim.x - 0.5 * sim.L, sim.y - 0.5 * np.max(sim.y))))
    # the shell (1.5 <d>) is wider than any contact (1.2 <d>): every partner of a mobile
    # grain is in the region, so each mobile grain's force sum has the same terms
    idx, hold = dep.region(g, 2.5, 1.5)
    assert 5 < (~hold).sum() < len(idx) < sim.n
    reg = dep.simulation(sim.model, sim.alpha, idx, hold)
    mov = reg.fixed == 0
    assert np.all(reg.fixed[hold] == 1)
    for k in FORCES:
        np.testing.assert_array_equal(getattr(reg, k)[mov], getattr(sim, k)[idx[mov]])
    # push the region's mobile grains and let them move; writing back changes only them
    reg.vx[mov] = 0.3
    reg.run(300)
    before = dep.arrays()
    dep.write_back(reg, idx)
    after = dep.arrays()
    moved = np.zeros(sim.n, bool)
    moved[idx[mov]] = True
    for k in ("x", "y", "vx", "vy", "w"):
        np.testing.assert_array_equal(after[k][~moved], before[k][~moved])
        np.testing.assert_array_equal(after[k][moved], getattr(reg, k)[mov])
    assert np.all(after["x"][moved] != before["x"][moved])
    # springs not touching a moved grain are kept, those touching one are the region's
    untouched = ~(moved[after["spring_i"]] | moved[after["spring_j"]])
    old = ~(moved[before["spring_i"]] | moved[before["spring_j"]])
    np.testing.assert_array_equal(after["spring_xi"][untouched], before["spring_xi"][old])
    ri, rj, rxi = reg.springs()
    touch = mov[ri] | mov[rj]
    assert sorted(zip(idx[ri[touch]], idx[rj[touch]], rxi[touch])) == sorted(
        zip(after["spring_i"][~untouched], after["spring_j"][~untouched], after["spring_xi"][~untouched]))


def test_deposit_grows_and_restores_exactly():
    sim = _static_layer()
    dep = _deposit_of(sim)
    k = dep.add(1.0, float(np.max(sim.y)) + 3.0, 0.5, 1.0)     # beyond the initial capacity
    assert k == sim.n and dep.n == sim.n + 1
    other = Deposit(sim.x[:3], sim.y[:3], sim.radius[:3], sim.mass[:3], sim.fixed[:3], sim.L)
    other.restore(dep.arrays())
    a, b = dep.simulation(sim.model, sim.alpha), other.simulation(sim.model, sim.alpha)
    for name in ("x", "y", "xi") + FORCES:      # both lists built at the same positions
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    for name in FORCES:
        np.testing.assert_array_equal(getattr(a, name)[:sim.n], getattr(sim, name))
