"""Vibration modes of a static layer: the stiffness is the linear response's, the trace sum
rule by hand, no unstable sticking mode, the modes give back the linear response, and the
sliding rule removes exactly the quasi-sliding tangential springs."""
import numpy as np
import pytest

from incline.modes import DynamicalMatrix, analyse_layer
from incline.modes.defaults import ZERO_TOL
from incline.modes.quantities import classify, static_response
from incline.modes.spectrum import full_spectrum, lowest_modes
from incline.prepare import PrepareConfig, prepare_layer
from incline.response.linear import LinearResponse


@pytest.fixture(scope="module")
def layer():
    return prepare_layer(PrepareConfig(prep="RL", alpha=10.0, n_grains=200, seed=3))


@pytest.fixture(scope="module")
def dm(layer):
    return DynamicalMatrix(layer)


# A wider quasi-sliding threshold (mobilisation >= 0.6): with the micro analysis's epsilon
# this small layer has no quasi-sliding contact at all.
WIDE = 0.4


@pytest.fixture(scope="module")
def dm_wide(layer):
    d = DynamicalMatrix(layer, epsilon=WIDE)
    assert d.quasi_sliding.sum() >= 5
    return d


def test_stiffness_is_the_linear_responses(layer, dm):
    """On a grounded layer the sticking K is the symmetric part of LinearResponse's K with
    no contact sliding, on the same dofs; and the asymmetry is the ft geometric term's."""
    lr = LinearResponse(layer, eps=-1.0)
    assert not lr.sliding.any()
    np.testing.assert_array_equal(dm.dof, lr.dof)
    K = lr.K.toarray()
    np.testing.assert_allclose(dm.K["sticking"].toarray(), 0.5 * (K + K.T), rtol=0,
                               atol=1e-12 * np.abs(K).max())
    assert 0 < dm.asymmetry < 1e-2


def test_trace_sum_rule_by_hand(layer, dm_wide):
    """sum omega^2 = tr(M^-1 K) = sum over contacts, over each mobile grain g of the
    contact, of (kn + kt - fn/|l|)/m_g (translations) + kt R_g^2 / (m_g R_g^2 / 2)
    (rotation); the sliding rule takes 3 kt / m_g off per quasi-sliding contact."""
    x, y, R = layer.x.values, layer.y.values, layer.radius.values
    m, fixed = layer.mass.values, layer.fixed.values.astype(bool)
    kn, kt, L = (float(layer.attrs[k]) for k in ("kn", "kt", "L"))
    mu = float(layer.attrs["mu"])
    total = {"sticking": 0.0, "sliding": 0.0}
    for i, j, fn, ft in zip(layer.contact_i.values, layer.contact_j.values,
                            layer.fn.values, layer.ft.values):
        lx = x[j] - x[i]; lx -= L * round(lx / L)
        ell = np.hypot(lx, y[j] - y[i])
        qs = abs(ft) >= (1 - WIDE) * mu * fn
        for g in (i, j):
            if fixed[g]:
                continue
            stick = (kn + kt - fn / ell) / m[g] + kt * R[g] ** 2 / (0.5 * m[g] * R[g] ** 2)
            total["sticking"] += stick
            total["sliding"] += stick - (3 * kt / m[g] if qs else 0.0)
    for rule in total:
        w, _ = full_spectrum(dm_wide.matrix(rule), vectors=False)
        assert w.sum() == pytest.approx(total[rule], rel=1e-12)
    assert total["sliding"] < total["sticking"]


def test_sticking_spectrum_is_stable_and_sliding_adds_soft_modes(layer, dm, dm_wide):
    ws, _ = full_spectrum(dm.matrix("sticking"), vectors=False)
    scale = dm.kn
    assert dm.n_rattlers + dm.n_floating < 10
    zero, neg, pos = classify(ws, scale, ZERO_TOL, ZERO_TOL)
    assert not neg.any() and ws.min() > -1e-12 * ws.max()
    wl, _ = full_spectrum(dm_wide.matrix("sliding"), vectors=False)
    # removing springs lowers every eigenvalue (Weyl: K_sliding <= K_sticking)
    assert (wl <= ws + 1e-9 * ws.max()).all()
    assert wl.sum() < ws.sum()


def test_modes_give_back_the_linear_response(layer, dm):
    """K u = f solved through the modes equals LinearResponse's solve: exactly (round-off)
    for the symmetric K of a layer without tangential forces, and to the size of the
    antisymmetric part with them."""
    rng = np.random.default_rng(0)
    flat = layer.copy(deep=True)
    flat["ft"][:] = 0.0
    for ds, tol in ((flat, 1e-8), (layer, None)):
        d = DynamicalMatrix(ds)
        w, e = full_spectrum(d.matrix("sticking"))
        _, _, pos = classify(w, d.kn, ZERO_TOL, ZERO_TOL)
        assert pos.all()
        grains = rng.choice(np.flatnonzero(d.dof >= 0), 5, replace=False)
        lr = LinearResponse(ds, eps=-1.0)
        f = lr.external_vector(grains, [rng.normal(size=5)], [rng.normal(size=5)])[:, 0]
        u = static_response(w, e, d.mass, f, pos)
        np.testing.assert_allclose(d.K["sticking"] @ u, f, rtol=0, atol=1e-9 * np.abs(f).max())
        u_lr, res = lr.solve(f)
        err = np.linalg.norm(u - u_lr) / np.linalg.norm(u_lr)
        if tol is not None:
            assert err < tol
        else:
            assert err < 20 * d.asymmetry, (err, d.asymmetry)


def test_lowest_modes_match_the_full_spectrum(dm):
    D = dm.matrix("sticking")
    w, e = full_spectrum(D)
    wk, ek = lowest_modes(D, 30, -1e-6 * dm.kn)
    np.testing.assert_allclose(wk, w[:30], rtol=1e-9, atol=1e-9 * w.max())
    overlap = np.abs(np.sum(ek * e[:, :30], axis=0))
    assert (overlap[:29] > 1 - 1e-6).all()   # last one may share a near-degenerate pair


def test_dataset_of_a_layer(layer):
    ds = analyse_layer(layer)
    n = ds.attrs["n_dof"]
    assert ds.sizes["mode"] == n and list(ds.contact_rule.values) == ["sticking", "sliding"]
    w = ds["omega_sq"].values
    assert (np.diff(w, axis=1) >= 0).all()
    # D(omega) integrates to the share of positive modes
    width = np.diff(ds["omega_bounds"].values, axis=1)[:, 0]
    share = (ds["dos"] * width).sum("omega").values
    pos = (w > ZERO_TOL * ds.attrs["kn"]).sum(1) / n
    np.testing.assert_allclose(share, pos, rtol=1e-12)
    pr, rot = ds["participation"].values, ds["rotational_fraction"].values
    assert ((pr > 0) & (pr <= 1 + 1e-12)).all() and ((rot >= 0) & (rot <= 1 + 1e-12)).all()
    assert (ds["maxwell_count"] == n - ds["n_constraints"]).all()
    assert (ds["n_zero"] >= np.maximum(ds["maxwell_count"], 0)).all()
    k = analyse_layer(layer, method="lowest", k=40)
    np.testing.assert_allclose(k["omega_sq"].values, w[:, :40], rtol=1e-8, atol=1e-8 * w.max())
    np.testing.assert_allclose(k["dos"].values[:, :2], ds["dos"].values[:, :2])
    assert np.isnan(k["dos"].values[:, -1]).all()


def test_mechanisms_are_zero_or_unstable_never_stiff(layer, dm):
    """On a displacement that keeps every normal (and, sticking, tangential) constraint, K
    reduces to -sum fn/|l| (a_t.u)^2 <= 0 (the ft term needs a_n.u != 0): by min-max,
    zero + negative modes >= 3N - constraints. With (nearly) every contact sliding the layer
    is hypostatic and its prestress makes some mechanisms unstable; with the micro
    analysis's epsilon nothing is."""
    loose = DynamicalMatrix(layer, epsilon=0.99)
    assert loose.quasi_sliding.mean() > 0.9
    for d, rule in ((loose, "sliding"), (dm, "sliding"), (dm, "sticking")):
        w, _ = full_spectrum(d.matrix(rule), vectors=False)
        zero, neg, _ = classify(w, d.kn, ZERO_TOL, ZERO_TOL)
        maxwell = d.ndof - d.constraints(rule)
        assert zero.sum() + neg.sum() >= max(0, maxwell)
        if d is loose:
            assert maxwell > 0 and neg.sum() > 0 and zero.sum() > 0
        else:
            assert maxwell < 0 and neg.sum() == 0 and zero.sum() == 0
