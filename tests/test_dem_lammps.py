"""Cross-check of our contact forces against LAMMPS's granular Hooke model (issue 2).

The same static configuration is handed to LAMMPS through our export (read_data of the
exported data file, the exported setup commands); LAMMPS evaluates its forces at ``run 0``
(no history update in setup, as ours with update_history=False) and we compare.

Tolerance: the normal force kn (R_i + R_j - r) takes the difference of two numbers of
order 1 to get an overlap of order 10^-3, so it inherits the absolute round-off of the
centre distance r, about an ulp of the coordinates (LAMMPS's periodic ghosts sit at x + L,
rounded), times kn: kn * 2 eps * X with X the largest coordinate (L or the layer's top).
On top of that each code sums terms in its own order: 64 eps times the magnitudes of the
summed terms. A grain's force gathers its contacts' errors. At kn = 1000 and X = 14 this
is ~6e-12 <m> g (measured: 4e-13) — round-off, 10^8 times below any modelling difference (the tests below
see, for example, LAMMPS's per-unit-mass damping of gran/hooke/history at 1e-3).
"""
import math
import os

import numpy as np
import pytest

from required import missing

# the PyPI wheel "lammps[mpi]" is needed; export.lammps_class() loads MPICH's libmpi. The
# Makefile installs it and `make test` sets INCLINE_REQUIRE_LAMMPS=1: there a missing or
# broken lammps fails these tests instead of skipping them.
try:
    import lammps  # noqa: F401
    NO_LAMMPS = ""
except ImportError as exc:
    NO_LAMMPS = (f"the lammps Python package is not installed ({exc}; pip install "
                 "'lammps[mpi]==2025.7.22.4.0'): LAMMPS cross-checks not run")

from dem_helpers import rain_layer  # noqa: E402
from incline.dem import export  # noqa: E402

EPS = np.finfo(float).eps
pytestmark = pytest.mark.lammps


@pytest.fixture(autouse=True, scope="module")
def lammps_installed():
    if NO_LAMMPS:
        missing("lammps", NO_LAMMPS)


@pytest.fixture(scope="module")
def lmp_class():
    try:
        return export.lammps_class()
    except ImportError as exc:
        missing("lammps", f"the lammps Python package is present but its library does not "
                f"load: {exc}")


@pytest.fixture(scope="module")
def static_layer():
    sim = rain_layer(n=100, L=14.0, seed=7, alpha=10.0)
    sim.run(3000)
    assert sim.run_to_static(200.0, gamma=2.0) == "static"
    return sim


def _lammps_forces(lmp_class, sim, tmp_path, pair, run="run 0"):
    export.write_lammps(sim, tmp_path, pair=pair)
    lmp = lmp_class(cmdargs=["-log", "none", "-screen", "none"])
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        for c in export.lammps_setup(sim, export.DATA_NAME, pair):
            lmp.command(c)
        lmp.command("compute pl all pair/local force cutoff radius")
        lmp.command("compute pp all property/local patom1 patom2 cutoff radius")
        lmp.command(run)
        from lammps import LMP_STYLE_LOCAL, LMP_TYPE_ARRAY, LMP_TYPE_VECTOR
        fpair = np.array(lmp.numpy.extract_compute("pl", LMP_STYLE_LOCAL, LMP_TYPE_VECTOR), float)
        ids = np.array(lmp.numpy.extract_compute("pp", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY), float)
        nloc = lmp.extract_global("nlocal")
        assert nloc == sim.n
        atom = lambda name: np.array(lmp.numpy.extract_atom(name))[:nloc]
        order = np.argsort(atom("id"))
        f, tq, mass = atom("f")[order], atom("torque")[order], atom("rmass")[order]
        x = atom("x")[order]
    finally:
        os.chdir(cwd)
        lmp.close()
    ij = np.sort(ids.astype(np.int64) - 1, axis=1).reshape(-1, 2)
    return dict(fn=fpair, ij=ij, f=f, tq=tq, mass=mass, x=x)


def _ours(sim):
    c = sim.contacts()
    return c, sim.fx.copy(), sim.fy.copy(), sim.tq.copy()


def _grain_scale(sim, c):
    """Sum of |terms| in each grain's force sum: contact forces and weight."""
    s = sim.mass.copy()
    mag = np.abs(c["fn"]) + np.abs(c["ft"])
    np.add.at(s, c["i"], mag)
    np.add.at(s, c["j"], mag)
    return s


def _contact_tol(sim, fn):
    X = max(sim.L, float(np.max(np.abs(sim.y) + sim.radius)))
    return 2 * EPS * sim.model.kn * X + 64 * EPS * np.abs(fn)


def _compare(sim, got, c, fx, fy, tq):
    mob = sim.fixed == 0
    # masses: data file holds m / (pi r^2), LAMMPS's set density/disc gives rho pi r^2
    np.testing.assert_allclose(got["mass"], sim.mass, rtol=8 * EPS, atol=0)
    # the same contacts, the same normal forces
    ours = {(int(i), int(j)): fn for i, j, fn in zip(c["i"], c["j"], c["fn"])}
    theirs = {(int(a), int(b)): fn for (a, b), fn in zip(got["ij"], got["fn"])}
    assert set(theirs) == set(ours)
    assert len(ours) > 1.5 * mob.sum()  # a real contact network
    keys = list(ours)
    diff = np.array([abs(theirs[k] - ours[k]) for k in keys])
    assert np.all(diff <= _contact_tol(sim, np.array([ours[k] for k in keys])))
    # per-atom net forces (contacts + gravity) and torques on mobile grains
    ncon = np.zeros(sim.n)
    np.add.at(ncon, c["i"], 1)
    np.add.at(ncon, c["j"], 1)
    tol = (ncon * _contact_tol(sim, 0.0) + 64 * EPS * _grain_scale(sim, c))[mob]
    assert np.all(np.abs(got["f"][mob, 0] - fx[mob]) <= tol)
    assert np.all(np.abs(got["f"][mob, 1] - fy[mob]) <= tol)
    assert np.all(np.abs(got["tq"][mob, 2] - tq[mob]) <= tol * sim.radius[mob])
    print(f"max |dfn| = {diff.max():.3g}, max |dF| = "
          f"{np.max(np.abs(got['f'][mob, :2] - np.c_[fx, fy][mob])):.3g}, tol ~ {tol.min():.3g}")


@pytest.mark.parametrize("pair", export.PAIR_STYLES)
def test_static_forces_agree_with_lammps(lmp_class, static_layer, tmp_path, pair):
    sim = static_layer.subset(np.ones(static_layer.n, bool))
    sim.vx[:] = 0.0
    sim.vy[:] = 0.0
    sim.w[:] = 0.0
    sim.set_springs([], [], [])   # no springs; forces at the edited velocities
    c, fx, fy, tq = _ours(sim)
    got = _lammps_forces(lmp_class, sim, tmp_path, pair)
    _compare(sim, got, c, fx, fy, tq)
    # the layer is static under our forces with its springs; without them (as LAMMPS sees
    # it, zero tangential history) net forces are no longer zero: the check is not vacuous
    assert np.max(np.hypot(fx, fy)[sim.fixed == 0]) > 1e-3


def _shaken(layer, seed):
    """A copy of the layer with random velocities and spins and no tangential springs."""
    sim = layer.subset(np.ones(layer.n, bool))
    rng = np.random.default_rng(seed)
    mob = sim.fixed == 0
    sim.vx[mob] = rng.normal(0, 0.05, mob.sum())
    sim.vy[mob] = rng.normal(0, 0.05, mob.sum())
    sim.w[mob] = rng.normal(0, 0.1, mob.sum())
    sim.set_springs([], [], [])   # no springs; forces at the edited velocities
    return sim


def test_normal_damping_agrees_with_lammps_granular_tsuji(lmp_class, static_layer, tmp_path):
    # the 'granular' export's Tsuji damping equals ours, -2 zeta sqrt(kn m_eff) v_n, for
    # every pair: random velocities and spins on the static layer, forces at run 0
    sim = _shaken(static_layer, seed=1)
    c, fx, fy, tq = _ours(sim)
    # damping is a sizeable part of the normal forces here (the test sees it)
    kn_delta = sim.model.kn * c["delta"]
    assert np.max(np.abs(c["fn"] - kn_delta)) > 0.05 * np.max(kn_delta)
    got = _lammps_forces(lmp_class, sim, tmp_path, "granular")
    _compare(sim, got, c, fx, fy, tq)


def test_hooke_history_damping_is_per_unit_effective_mass(lmp_class, static_layer, tmp_path):
    # what the export documents for gran/hooke/history: LAMMPS's normal force is
    # kn delta - m_eff gamma_n v_n (clamped at 0), gamma_n = 2 zeta sqrt(kn / m_ref)
    sim = _shaken(static_layer, seed=2)
    c, *_ = _ours(sim)
    i, j = c["i"], c["j"]
    vn = (sim.vx[j] - sim.vx[i]) * c["nx"] + (sim.vy[j] - sim.vy[i]) * c["ny"]
    mi, mj = sim.mass[i], sim.mass[j]
    meff = np.where(sim.fixed[i] == 1, mj, np.where(sim.fixed[j] == 1, mi, mi * mj / (mi + mj)))
    damp = meff * export.gamma_n_hooke(sim) * vn
    expected = np.maximum(0.0, sim.model.kn * c["delta"] - damp)
    got = _lammps_forces(lmp_class, sim, tmp_path, "hooke/history")
    theirs = {(int(a), int(b)): fn for (a, b), fn in zip(got["ij"], got["fn"])}
    lam = np.array([theirs[(int(a), int(b))] for a, b in zip(i, j)])
    assert np.all(np.abs(lam - expected) <= _contact_tol(sim, expected) + 64 * EPS * np.abs(damp))
    # and it differs from ours wherever m_eff is not the reference pair's
    assert np.max(np.abs(lam - c["fn"])) > 1e-3 * np.max(c["fn"])


def test_tsuji_input_matches_our_damping():
    for zeta in (0.05, 0.2553, 0.5):
        e_star = export.tsuji_input_for(2 * zeta)
        assert 0.0 <= e_star <= 1.0
        assert export.tsuji_alpha(e_star) == pytest.approx(2 * zeta, rel=1e-14)
    with pytest.raises(ValueError, match="Tsuji"):
        export.tsuji_input_for(2.0)
    assert math.isclose(export.tsuji_alpha(0.0), 1.2728)


@pytest.mark.parametrize("pair", export.PAIR_STYLES)
def test_exported_script_continues_the_layer_in_lammps(lmp_class, static_layer, tmp_path, pair):
    # the script a user runs (`lmp -in in.incline`), as written, for 500 steps
    export.write_lammps(static_layer, tmp_path, pair=pair, nsteps=500)
    lmp = lmp_class(cmdargs=["-log", "none", "-screen", "none"])
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        lmp.file(export.SCRIPT_NAME)
        ke = lmp.extract_variable("ke_grain")
        nloc = lmp.extract_global("nlocal")
        order = np.argsort(np.array(lmp.numpy.extract_atom("id"))[:nloc])
        x = np.array(lmp.numpy.extract_atom("x"))[:nloc][order]
        assert lmp.extract_global("ntimestep") == 500
    finally:
        os.chdir(cwd)
        lmp.close()
    assert (tmp_path / "final.data").is_file() and (tmp_path / "traj.lammpstrj").is_file()
    assert nloc == static_layer.n
    # springs restart at zero: every contact must slide by f_t / kt again to recover its
    # friction force (up to mu f_n / kt ~ 0.5 * 10 / 500 = 0.01 <d> at the base), so grains
    # move by a few of those over a column (measured 0.023 <d>), but the layer holds
    assert ke < 1e-3
    mob = static_layer.fixed == 0
    dx = np.mod(x[mob, 0] - static_layer.x[mob] + 0.5 * static_layer.L, static_layer.L) - 0.5 * static_layer.L
    assert np.max(np.hypot(dx, x[mob, 1] - static_layer.y[mob])) < 0.05
    assert np.array_equal(x[~mob, :2], np.c_[static_layer.x, static_layer.y][~mob])  # frozen base


def test_rolling_resistance_forces_and_torques_agree_with_lammps_rolling_sds(lmp_class, static_layer,
                                                                            tmp_path):
    # issue 19 item 5: our rolling spring-dashpot-slider against LAMMPS's
    # `pair granular ... rolling sds kr 0 mu_r`. LAMMPS reads no contact history, and at
    # run 0 every spring (tangential and rolling) is zero, so the check is one step from a
    # spring-free state with random spins: after the step both codes hold xi = v_t dt and
    # r = R_eff (w_j - w_i) dt (the same half-step velocities, from the same forces), and
    # the forces and torques of step 1 are compared. mu_r and the spins are such that part
    # of the contacts are at the rolling limit (rescaled) and part below it.
    import dataclasses
    from incline.dem.engine import Simulation
    mu_r = 0.05
    base = static_layer
    model = dataclasses.replace(base.model, rolling_friction=mu_r)
    sim = Simulation(base.x, base.y, base.radius, base.mass, base.fixed, base.L, model,
                     base.alpha, skin=base.skin, y_lo=base.y_lo, y_hi=base.y_hi)
    rng = np.random.default_rng(3)
    mob = sim.fixed == 0
    sim.vx[mob] = rng.normal(0, 0.05, mob.sum())
    sim.vy[mob] = rng.normal(0, 0.05, mob.sum())
    sim.w[mob] = rng.normal(0, 1.0, mob.sum())
    sim.set_springs([], [], [])
    got = _lammps_forces(lmp_class, sim, tmp_path, "granular", run="run 1")
    f, tq, x = got["f"], got["tq"], got["x"]
    sim.run(1)
    c = sim.contacts()
    reff = sim.radius[c["i"]] * sim.radius[c["j"]] / (sim.radius[c["i"]] + sim.radius[c["j"]])
    at_limit = np.abs(c["mr"]) >= mu_r * reff * c["fn"] * (1 - 1e-12)
    assert 0.2 * at_limit.size < at_limit.sum() < 0.8 * at_limit.size   # both regimes seen
    assert np.all(np.abs(c["mr"]) <= mu_r * reff * c["fn"] * (1 + 1e-12))
    # the same positions after the step (same integrator, same initial forces)
    np.testing.assert_array_equal(x[mob, :2], np.c_[sim.x, sim.y][mob])
    ncon = np.zeros(sim.n)
    np.add.at(ncon, c["i"], 1)
    np.add.at(ncon, c["j"], 1)
    scale = _grain_scale(sim, c) + np.bincount(c["i"], np.abs(c["mr"]), sim.n) \
        + np.bincount(c["j"], np.abs(c["mr"]), sim.n)
    tol = (ncon * _contact_tol(sim, 0.0) + 64 * EPS * scale)[mob]
    assert np.all(np.abs(f[mob, 0] - sim.fx[mob]) <= tol)
    assert np.all(np.abs(f[mob, 1] - sim.fy[mob]) <= tol)
    # torques. pair granular (LAMMPS 2025.7) puts the tangential force at the lever arm
    # R - delta/2 (the contact point between the overlapping discs), ours at R: the torque
    # LAMMPS must give is rebuilt from our contact forces with its arms, plus our rolling
    # moments (+mr on j, -mr on i). Without rolling resistance the rolling part is zero and
    # the difference from sim.tq is sum(ft delta / 2), of order 1e-2 here (seen below).
    expect = np.zeros(sim.n)
    np.add.at(expect, c["i"], -(sim.radius[c["i"]] - 0.5 * c["delta"]) * c["ft"] - c["mr"])
    np.add.at(expect, c["j"], -(sim.radius[c["j"]] - 0.5 * c["delta"]) * c["ft"] + c["mr"])
    assert np.all(np.abs(tq[mob, 2] - expect[mob]) <= tol * sim.radius[mob])
    arm = np.zeros(sim.n)
    np.add.at(arm, c["i"], 0.5 * c["delta"] * c["ft"])
    np.add.at(arm, c["j"], 0.5 * c["delta"] * c["ft"])
    np.testing.assert_allclose(expect[mob] - sim.tq[mob], arm[mob], rtol=1e-9, atol=1e-15)
    # the rolling moments are a sizeable part of the torques (the check is not vacuous)
    roll = np.bincount(c["j"], c["mr"], sim.n) - np.bincount(c["i"], c["mr"], sim.n)
    assert np.max(np.abs(roll[mob])) > 1e3 * np.max(tol * sim.radius[mob])


def test_hooke_history_export_refuses_rolling_resistance(static_layer):
    import dataclasses
    from incline.dem.engine import Simulation
    b = static_layer
    sim = Simulation(b.x, b.y, b.radius, b.mass, b.fixed, b.L,
                     dataclasses.replace(b.model, rolling_friction=0.1), b.alpha)
    with pytest.raises(ValueError, match="rolling_friction"):
        export.pair_commands(sim, "hooke/history")
    assert "rolling sds 500.0 0.0 0.1 " in export.pair_commands(sim, "granular")[1]
