"""Incremental (path-following) Coulomb response: by hand on a grain in a pocket, the
linear response where nothing reaches the cone, Coulomb admissibility and equilibrium of
the end state, the Woodbury solver against a fresh factorization, and a stalled path.
(Against the ramped DEM relaxation: tests/test_response_dynamic.py.)"""
import numpy as np
import pytest

from incline.layer import make_layer_dataset
from incline.response.incremental import BaseSolver, initial_state, path_loads, path_response
from incline.response.linear import ContactState, LinearResponse
from incline.response.synthetic import jittered_packing

MU = 0.5


def _pocket(fn0=1.0 / np.sqrt(3.0)):
    """A grain (2) on two fixed ones (0, 1), normals at 60 deg from horizontal, carrying
    its weight 1 frictionlessly split: fn = 1 / (2 sin 60) on each contact."""
    c, s = 0.5, np.sqrt(3) / 2
    x = np.array([5.0 - 0.99 * c, 5.0 + 0.99 * c, 5.0]); y = np.array([0.0, 0.0, 0.99 * s])
    ci, cj = np.array([0, 1]), np.array([2, 2])
    lx = x[cj] - x[ci]; ly = y[cj] - y[ci]; d = np.hypot(lx, ly)
    return make_layer_dataset(x, y, np.full(3, 0.5), np.ones(3), np.array([1, 1, 0]), ci, cj,
                              lx / d, ly / d, np.array([fn0, fn0]), np.zeros(2), alpha=0,
                              mu=MU, kn=1000.0, kt=500.0, L=20.0, dt=1e-3, seed=0,
                              prep="hand", outcome="static")


def _push(lr, grain, theta, F0):
    F = np.zeros(lr.ndof)
    a = np.deg2rad(theta)
    F[lr.dof[grain]] = F0 * np.sin(a); F[lr.dof[grain] + 1] = -F0 * np.cos(a)
    return F


def _end_forces(lr, ch):
    return lr.fn + ch["dfn_spring"], lr.ft + ch["dft_spring"]


def test_pocket_by_hand():
    """Pushed sideways, the grain's contacts stick until one reaches the cone (at the load
    the linear solve predicts), then that one slides. With it on the cone the grain is
    statically determinate: torque balance gives ft_2 = -ft_1 = -s mu fn_1, and the two
    force components give fn_1, fn_2; the path ends there."""
    ds = _pocket()
    lr = LinearResponse(ds, eps=0.0)
    th, F0 = 60.0, 0.8
    # where the linear response reaches the cone
    u, _ = lr.solve(_push(lr, 2, th, 1.0))
    ch1 = lr.contact_changes(u)
    lam = []
    for c in range(2):
        for sg in (1, -1):
            a = ch1["dft_spring"][c] - sg * MU * ch1["dfn_spring"][c]
            if sg * a > 0 or a != 0:
                x = (sg * MU * lr.fn[c] - lr.ft[c]) / a
                if x > 0:
                    lam.append(x)
    lam_star = min(lam)
    assert 0.0 < lam_star < F0
    # below it: the linear response, no event
    below, ib = path_response(lr, _push(lr, 2, th, 0.9 * lam_star))
    lin = lr.contact_changes(lr.solve(_push(lr, 2, th, 0.9 * lam_star))[0])
    assert ib["events"] == 0 and ib["status"] == 0
    np.testing.assert_allclose(below["dfn"], lin["dfn"], rtol=1e-10)
    # above it: one contact slides; the end forces are the determinate ones
    ch, info = path_response(lr, _push(lr, 2, th, F0))
    assert info["status"] == 0 and info["n_slid"] == 1 and info["n_sliding_end"] == 1
    fn, ft = _end_forces(lr, ch)
    k = int(np.argmax(np.abs(ft) / (MU * fn)))
    s = np.sign(ft[k])
    n = np.column_stack([ds.nx.values, ds.ny.values]); t = np.column_stack([-n[:, 1], n[:, 0]])
    a = np.deg2rad(th)
    ext = np.array([F0 * np.sin(a), -1.0 - F0 * np.cos(a)])   # weight 1 plus the push
    # unknowns fn_k, fn_o with ft_k = s mu fn_k, ft_o = -ft_k: sum of forces on 2 = -ext
    o = 1 - k
    A = np.column_stack([n[k] + s * MU * t[k] - s * MU * t[o], n[o]])
    fk, fo = np.linalg.solve(A, -ext)
    # the hand solution takes the static normals; the contact frames turn under the load
    # by ~ u / |l|, which moves the spring forces by up to fn u / |l| (geometric terms)
    geo = 2.0 * fn.max() * info["u_max"] / 0.99
    assert geo < 5e-3
    np.testing.assert_allclose([fn[k], fn[o]], [fk, fo], rtol=0, atol=geo)
    np.testing.assert_allclose(ft[k], s * MU * fn[k], rtol=1e-12)
    np.testing.assert_allclose(ft[o], -ft[k], rtol=0, atol=geo)
    assert abs(ft[o]) < MU * fn[o]


def test_equals_the_linear_response_when_nothing_reaches_the_cone():
    ds = jittered_packing(12, 6, seed=6, frac_sliding=0.0)
    lr = LinearResponse(ds, eps=0.0)
    g = np.flatnonzero(lr.dof >= 0)[-2:]
    a, _, _ = lr.point_loads(g, [0.0, 30.0], 0.01)
    b, _, info = path_loads(lr, g, [0.0, 30.0], 0.01)
    assert (info["events"] == 0).all() and (info["status"] == 0).all()
    np.testing.assert_allclose(b["dfn"], a["dfn"], rtol=0, atol=1e-10 * np.abs(a["dfn"]).max())
    np.testing.assert_allclose(b["dft"], a["dft"], rtol=0, atol=1e-10 * np.abs(a["dft"]).max())


@pytest.fixture(scope="module")
def loaded():
    """A packing with 20 % of its contacts on the cone, pushed hard enough (5 times the
    weight of a grain) for contacts to reach the cone, open or stick again on the way."""
    ds = jittered_packing(20, 8, seed=3, frac_sliding=0.2)
    lr = LinearResponse(ds, eps=0.0)
    g = int(np.flatnonzero(lr.dof >= 0)[-3])
    return ds, lr, g


@pytest.mark.parametrize("theta", [0.0, -60.0, 60.0])
def test_end_state_is_admissible_and_balanced(loaded, theta):
    ds, lr, g = loaded
    F0 = 5.0
    ch, info = path_response(lr, _push(lr, g, theta, F0))
    assert info["status"] == 0 and info["lam"] == 1.0 and info["unresolved"] == 0
    assert info["events"] >= (1 if theta else 0)
    fn, ft = _end_forces(lr, ch)
    assert (fn >= -1e-9).all()
    assert (np.abs(ft) <= MU * np.maximum(fn, 0) * (1 + 1e-9) + 1e-12).all()
    # every mobile grain balanced by the change of its contact forces (static frame)
    n = np.column_stack([ds.nx.values, ds.ny.values]); t = np.column_stack([-n[:, 1], n[:, 0]])
    dF = ch["dfn"][:, None] * n + ch["dft"][:, None] * t          # on j, minus on i
    net = np.zeros((ds.sizes["grain"], 2))
    np.add.at(net, lr.cj, dF); np.add.at(net, lr.ci, -dF)
    a = np.deg2rad(theta)
    net[g] += F0 * np.array([np.sin(a), -np.cos(a)])
    mobile = lr.dof >= 0
    assert np.abs(net[mobile]).max() < 1e-8 * F0
    # the substrate carries the whole overload
    np.testing.assert_allclose(net[ds.fixed.values.astype(bool)].sum(0),
                               F0 * np.array([np.sin(a), -np.cos(a)]), atol=1e-8 * F0)


def test_woodbury_solves_match_a_fresh_factorization(loaded):
    ds, lr, g = loaded
    active, sliding, sign = initial_state(lr)
    solver = BaseSolver(lr, active, sliding, sign)
    rng = np.random.default_rng(0)
    st_sl = sliding.copy(); st_sg = sign.copy(); st_ac = active.copy()
    flip = rng.choice(np.flatnonzero(~sliding), 10, replace=False)
    st_sl[flip] = True; st_sg[flip] = rng.choice([-1.0, 1.0], 10)
    st_sl[np.flatnonzero(sliding)[:3]] = False
    st_sg[np.flatnonzero(sliding)[:3]] = 0.0
    st_ac[flip[:2]] = False; st_sl[flip[:2]] = False; st_sg[flip[:2]] = 0.0
    changes = {int(c): solver.change(int(c), st_ac, st_sl, st_sg)
               for c in np.flatnonzero((st_sl != sliding) | (st_ac != active))}
    F = _push(lr, g, 30.0, 1.0)
    u, res = solver.solve(F, solver.lu.solve(F), changes)
    K = lr.stiffness(ContactState(st_ac, st_sl, st_sg, None, None))
    ref, _ = lr._solve_with(K, lr.factorize(K), F)
    assert res < 1e-10
    np.testing.assert_allclose(u, ref, rtol=0, atol=1e-9 * np.abs(ref).max())


def test_a_path_without_a_quasi_static_branch_is_reported():
    """The grain in its pocket pushed sideways by more than friction can hold: once both
    contacts slide the grain is a mechanism; the path stops there (status 2), short of F0."""
    ds = _pocket()
    lr = LinearResponse(ds, eps=0.0)
    ch, info = path_response(lr, _push(lr, 2, 90.0, 5.0))
    assert info["status"] == 2 and 0.0 < info["lam"] < 1.0


def test_a_near_pair_closes_on_the_path():
    """A fixed grain beside the grain in its pocket, 1e-4 <d> apart: a push towards it
    brings them into contact on the way (an open near pair, ``near_gap``), which then
    carries part of the load; the grain stays balanced and the new contact compressed."""
    c, s = 0.5, np.sqrt(3) / 2
    fn0 = 1.0 / np.sqrt(3.0)
    x = np.array([5.0 - 0.99 * c, 5.0 + 0.99 * c, 5.0, 5.0 + 1.0 + 1e-4])
    y = np.array([0.0, 0.0, 0.99 * s, 0.99 * s])
    ci, cj = np.array([0, 1]), np.array([2, 2])
    lx = x[cj] - x[ci]; ly = y[cj] - y[ci]; d = np.hypot(lx, ly)
    ds = make_layer_dataset(x, y, np.full(4, 0.5), np.ones(4), np.array([1, 1, 0, 1]), ci, cj,
                            lx / d, ly / d, np.array([fn0, fn0]), np.zeros(2), alpha=0, mu=MU,
                            kn=1000.0, kt=500.0, L=20.0, dt=1e-3, seed=0, prep="hand",
                            outcome="static")
    far = LinearResponse(ds, eps=0.0)
    near = LinearResponse(ds, eps=0.0, near_gap=0.05)
    assert near.ci.size == 3 and near.n_static == 2 and near.overlap0[2] == pytest.approx(-1e-4)
    F0, th = 0.5, 90.0
    ch_far, i_far = path_response(far, _push(far, 2, th, F0))
    ch, info = path_response(near, _push(near, 2, th, F0))
    assert i_far["u_max"] > 1e-4                 # without it the grain moves further
    assert info["status"] == 0 and info["n_closed"] == 1
    fn, ft = _end_forces(near, ch)
    assert fn[2] > 0.1 * F0 and abs(ft[2]) <= MU * fn[2]
    n = np.column_stack([near.nx, near.ny]); t = np.column_stack([-n[:, 1], n[:, 0]])
    dF = ch["dfn"][:, None] * n + ch["dft"][:, None] * t
    on2 = np.where(near.cj == 2, 1.0, -1.0)[:, None] * dF     # force changes on grain 2
    np.testing.assert_allclose(on2.sum(0), -F0 * np.array([1.0, 0.0]), atol=1e-9)


def test_same_layer_and_loads_give_the_same_bits():
    from incline.response.api import respond
    ds = jittered_packing(20, 8, seed=3, frac_sliding=0.2)
    a = respond(ds, [0.0, -60.0, 60.0], 3, seed=2, method="incremental", F0=5.0)
    b = respond(ds, [0.0, -60.0, 60.0], 3, seed=2, method="incremental", F0=5.0)
    assert a.path_events.values.sum() > 0
    np.testing.assert_array_equal(a.sigma.values, b.sigma.values)
    np.testing.assert_array_equal(a.path_events.values, b.path_events.values)


def test_a_pivot_cycle_is_jumped_over_to_the_same_bits(monkeypatch):
    """A synthetic packing where the pivoting at one load cycles (Murty's rule ends only for
    P-matrices) until MAX_PIVOTS: jumping by whole periods over a repeated state gives the
    same path, bit for bit, with a fraction of the solves."""
    import incline.response.incremental as inc
    ds = jittered_packing(20, 8, seed=3, frac_sliding=0.2)
    lr = LinearResponse(ds, near_gap=inc.NEAR_GAP)
    grain = np.flatnonzero(lr.dof >= 0)[-20:][14]
    F = lr.load_vectors([grain], [60.0], 5.0)[:, 0]
    runs = {}
    for check_from in (inc.CYCLE_CHECK_FROM, 10 ** 9):
        monkeypatch.setattr(inc, "CYCLE_CHECK_FROM", check_from)
        solver = BaseSolver(lr, *initial_state(lr))
        calls = []
        solve = solver.solve
        monkeypatch.setattr(solver, "solve", lambda *a: calls.append(1) or solve(*a))
        runs[check_from] = path_response(lr, F, solver=solver) + (len(calls),)
    (ch, info, n_jump), (ch0, info0, n_all) = runs.values()
    assert info0["unresolved"] > 0 and info == info0
    for key in ch0:
        np.testing.assert_array_equal(ch[key], ch0[key])
    assert n_jump < n_all / 3, (n_jump, n_all)
