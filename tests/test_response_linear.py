"""Linear response: stiffness against finite differences of the naive contact forces,
solves against a dense solve and by hand, linearity, superposition, floppy grains."""
import numpy as np
import pytest

from incline.layer import make_layer_dataset
from incline.response.linear import LinearResponse
from incline.response.synthetic import jittered_packing
from naive_contacts import contact_force_vectors, fd_stiffness

# Central differences with step 1e-6 on forces up to ~1e2: round-off ~ 2e-16 * 1e2 / 1e-6
# ~ 2e-8, truncation ~ h^2 kn / |l|^2 ~ 1e-9; entries of K are ~ kn = 1e3.
FD_ATOL = 1e-6


@pytest.fixture(scope="module")
def small():
    # L = 4.9: contacts across the periodic boundary; 30 % of contacts on the Coulomb cone
    return jittered_packing(5, 3, seed=1, frac_sliding=0.3)


def test_stiffness_matches_finite_differences(small):
    lr = LinearResponse(small)
    assert lr.sliding.sum() > 3 and (~lr.sliding).sum() > 10
    Kfd = fd_stiffness(small, lr.dof >= 0, lr.sliding)
    K = lr.K.toarray()
    np.testing.assert_allclose(K, Kfd, rtol=0, atol=FD_ATOL)
    assert np.abs(K - K.T).max() > 1.0       # ft geometric and sliding terms: not symmetric


def test_contact_changes_match_naive_forces(small):
    lr = LinearResponse(small)
    rng = np.random.default_rng(3)
    N = small.sizes["grain"]
    U = np.zeros((N, 3))
    mob = lr.dof >= 0
    U[mob] = rng.normal(size=(mob.sum(), 3))
    u = U[mob].ravel()
    s = 1e-6
    fp, _ = contact_force_vectors(small, s * U, lr.sliding)
    fm, _ = contact_force_vectors(small, -s * U, lr.sliding)
    dF = (fp - fm) / (2 * s)
    ch = lr.contact_changes(u)
    n = np.column_stack([small.nx.values, small.ny.values]); t = np.column_stack([-n[:, 1], n[:, 0]])
    lin = ch["dfn"][:, None] * n + ch["dft"][:, None] * t
    np.testing.assert_allclose(lin, dF, rtol=0, atol=1e-5 * np.abs(dF).max())
    # sliding contacts follow the cone: dft = sign(ft) mu dfn
    sl = lr.sliding
    np.testing.assert_allclose(ch["dft_spring"][sl],
                               np.sign(small.ft.values[sl]) * 0.5 * ch["dfn_spring"][sl], rtol=1e-14)


def test_solve_matches_dense_solve_of_fd_stiffness():
    ds = jittered_packing(6, 4, seed=2, frac_sliding=0.1)
    lr = LinearResponse(ds)
    Kfd = fd_stiffness(ds, lr.dof >= 0, lr.sliding)
    grains = np.flatnonzero(lr.dof >= 0)[-3:]
    F = lr.external_vector(grains, [[0.3, -0.2, 0.1], [1.0, 0.0, -0.5]], [[-1.0, 0.4, 0.0], [0.0, -1.0, 0.2]])
    u, res = lr.solve(F)
    u_dense = np.linalg.solve(Kfd, F)
    cond = np.linalg.cond(Kfd)
    # relative error of the dense solve ~ cond * FD_ATOL / |K|
    tol = 10 * cond * FD_ATOL / np.abs(Kfd).max()
    assert tol < 1e-3
    np.testing.assert_allclose(u, u_dense, rtol=0, atol=tol * np.abs(u_dense).max())
    assert res.max() < 1e-12


def _layer(x, y, r, fixed, ci, cj, fn, ft, *, kt=500.0, L=20.0):
    x = np.asarray(x, float); y = np.asarray(y, float)
    ci = np.asarray(ci); cj = np.asarray(cj)
    lx = x[cj] - x[ci]; lx -= L * np.rint(lx / L); ly = y[cj] - y[ci]; d = np.hypot(lx, ly)
    return make_layer_dataset(x, y, r, np.ones(x.size), fixed, ci, cj, lx / d, ly / d, fn, ft,
                              alpha=0, mu=0.5, kn=1000.0, kt=kt, L=L, dt=1e-3, seed=0,
                              prep="hand", outcome="static")


def test_column_by_hand():
    # five discs stacked on a fixed one, centre distance 0.99, static forces = weight above
    k = 5
    y = 0.99 * np.arange(k + 1)
    ds = _layer(np.full(k + 1, 3.0), y, np.full(k + 1, 0.5), np.r_[1, np.zeros(k)],
                np.arange(k), np.arange(1, k + 1), np.arange(k, 0, -1.0), np.zeros(k))
    lr = LinearResponse(ds)
    u, res = lr.solve(lr.external_vector([k], [0.0], [-1.0])[:, 0])
    ch = lr.contact_changes(u)
    np.testing.assert_allclose(ch["dfn"], 1.0, rtol=1e-9)       # every contact carries F0
    np.testing.assert_allclose(ch["dft"], 0.0, atol=1e-9)
    np.testing.assert_allclose(u[1::3], -np.arange(1, k + 1) / 1000.0, rtol=1e-9)
    assert res < 1e-10


@pytest.mark.parametrize("theta", [0.0, 35.0, -60.0])
def test_frictionless_grain_on_two_by_hand(theta):
    # one grain on two fixed ones, normals at +-60 deg from horizontal, unloaded contacts,
    # kt = 0: statically determinate (rotation is a zero mode, handled by regularisation)
    c, s = 0.5, np.sqrt(3) / 2
    ds = _layer([5.0 - 0.99 * c, 5.0 + 0.99 * c, 5.0], [0.0, 0.0, 0.99 * s], [0.5] * 3, [1, 1, 0],
                [0, 1], [2, 2], [0.0, 0.0], [0.0, 0.0], kt=0.0)
    lr = LinearResponse(ds)
    th = np.deg2rad(theta)
    ch, res, _ = lr.point_loads([2], [theta], 1.0)
    # force balance: dfn1 (c, s) + dfn2 (-c, s) = -(sin th, -cos th)
    f1 = 0.5 * (-np.sin(th) / c + np.cos(th) / s)
    f2 = 0.5 * (np.sin(th) / c + np.cos(th) / s)
    np.testing.assert_allclose(ch["dfn"][0, 0], [f1, f2], rtol=1e-9, atol=1e-12)
    assert res.max() < 1e-10


def test_linearity_and_superposition(small):
    ds = jittered_packing(12, 6, seed=4)
    lr = LinearResponse(ds)
    g = np.flatnonzero(lr.dof >= 0)[[-1, -5]]
    a, _, _ = lr.point_loads(g[:1], [20.0], 1.0)
    b, _, _ = lr.point_loads(g[:1], [20.0], 0.5)
    c, _, _ = lr.point_loads(g[:1], [20.0], -1.0)
    np.testing.assert_allclose(b["dfn"], 0.5 * a["dfn"], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(c["dft"], -a["dft"], rtol=1e-12, atol=1e-15)
    def resp(grains, fx, fy):
        return lr.contact_changes(lr.solve(lr.external_vector(grains, fx, fy)[:, 0])[0])
    both = resp(g, [[0.2, -0.7]], [[-1.0, 0.3]])
    one = resp(g[:1], [0.2], [-1.0])
    two = resp(g[1:], [-0.7], [0.3])
    scale = np.abs(both["dfn"]).max()
    np.testing.assert_allclose(both["dfn"], one["dfn"] + two["dfn"], rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(both["dft"], one["dft"] + two["dft"], rtol=0, atol=1e-12 * scale)


def test_grains_without_load_path_are_removed():
    base = jittered_packing(6, 3, seed=5)
    N = base.sizes["grain"]; y0 = base.y.values.max() + 5
    # a lone grain and a touching pair floating above the layer
    x = np.r_[base.x.values, 1.0, 3.0, 3.99]; y = np.r_[base.y.values, y0, y0, y0]
    r = np.r_[base.radius.values, 0.5, 0.5, 0.5]
    ci = np.r_[base.contact_i.values, N + 1]; cj = np.r_[base.contact_j.values, N + 2]
    ds = make_layer_dataset(x, y, r, np.ones(x.size), np.r_[base.fixed.values, 0, 0, 0], ci, cj,
                            np.r_[base.nx.values, 1.0], np.r_[base.ny.values, 0.0],
                            np.r_[base.fn.values, 10.0], np.r_[base.ft.values, 0.0],
                            alpha=0, mu=0.5, kn=1000.0, kt=500.0, L=base.attrs["L"], dt=1e-3,
                            seed=0, prep="hand", outcome="static")
    lr = LinearResponse(ds)
    assert lr.n_removed == 3 and (lr.dof[N:] == -1).all()
    with pytest.raises(ValueError, match="no contact path"):
        lr.point_loads([N + 1], [0.0], 1.0)
    ch, res, _ = lr.point_loads([N - 1], [0.0], 1.0)
    assert ch["dfn"][0, 0, -1] == 0.0 and res.max() < 1e-12


def test_coulomb_correction_is_linear_when_nothing_slips():
    ds = jittered_packing(12, 6, seed=6, frac_sliding=0.0)
    lr = LinearResponse(ds)
    g = np.flatnonzero(lr.dof >= 0)[-2:]
    a, _, ia = lr.point_loads(g, [0.0, 30.0], 0.1)
    b, res, ib = lr.point_loads(g, [0.0, 30.0], 0.1, slip_iterations=5)
    assert (ib["status"] == 0).all() and (ib["n_slid"] == 0).all()
    np.testing.assert_allclose(b["dfn"], a["dfn"], rtol=0, atol=1e-12 * np.abs(a["dfn"]).max())


def test_coulomb_correction_respects_the_cone():
    # a grain resting on two fixed ones under gravity, pushed sideways hard enough that the
    # linear response takes a contact beyond Coulomb
    c, s = 0.5, np.sqrt(3) / 2
    fn0 = 1.0 / (2 * s)                              # gravity, frictionless split
    ds = _layer([5.0 - 0.99 * c, 5.0 + 0.99 * c, 5.0], [0.0, 0.0, 0.99 * s], [0.5] * 3, [1, 1, 0],
                [0, 1], [2, 2], [fn0, fn0], [0.0, 0.0])
    lr = LinearResponse(ds)
    th = 60.0
    lin, _, _ = lr.point_loads([2], [th], 0.8)
    opened, slip = lr.violations({k: v[0, 0] for k, v in lin.items()})
    assert slip >= 1 and opened == 0
    ch, res, info = lr.point_loads([2], [th], 0.8, slip_iterations=5)
    assert info["status"][0, 0] == 0 and info["n_slid"][0, 0] >= 1 and res[0, 0] < 1e-10
    fn1 = lr.fn + ch["dfn_spring"][0, 0]; ft1 = lr.ft + ch["dft_spring"][0, 0]
    assert (fn1 > 0).all()
    on_cone = np.isclose(np.abs(ft1), 0.5 * fn1, rtol=1e-12)
    assert on_cone.sum() == info["n_sliding"][0, 0] >= 1
    assert (np.abs(ft1[~on_cone]) < 0.5 * fn1[~on_cone]).all()
    # the load is carried: force balance on the grain with the corrected contact forces
    n = np.column_stack([ds.nx.values, ds.ny.values]); t = np.column_stack([-n[:, 1], n[:, 0]])
    dF = ch["dfn"][0, 0][:, None] * n + ch["dft"][0, 0][:, None] * t
    a = np.deg2rad(th)
    np.testing.assert_allclose(dF.sum(0), -0.8 * np.array([np.sin(a), -np.cos(a)]), atol=1e-10)


def test_many_quasi_sliding_contacts_are_flagged(caplog):
    """The linear method records the fraction of contacts it treats as sliding and warns
    above QUASI_SLIDING_WARN (where it was measured to depart from the DEM)."""
    import logging
    from incline.config import QUASI_SLIDING_EPS
    from incline.response.api import respond
    from incline.response.linear import QUASI_SLIDING_WARN
    from incline.response.loads import choose_load_grains
    from incline.response.synthetic import jittered_packing
    for frac, warned in ((0.0, False), (0.1, True)):
        ds = jittered_packing(20, 8, seed=1, frac_sliding=frac)
        caplog.clear()
        with caplog.at_level(logging.WARNING, logger="incline.response.linear"):
            out = respond(ds, [0.0], load_grains=choose_load_grains(ds, 1, 0))
        got = out.attrs["quasi_sliding_fraction"]
        mob = np.abs(ds.ft.values) / (ds.attrs["mu"] * ds.fn.values)
        assert got == pytest.approx(float(np.mean(mob >= 1 - QUASI_SLIDING_EPS)))
        assert (got > QUASI_SLIDING_WARN) == warned
        assert any("method='incremental'" in r.getMessage() for r in caplog.records) == warned
