"""Coarse-grained stress: kernel integrals against brute-force quadrature, normalisation
and periodic images, frame signs, and the static stress of a stack under gravity."""
import numpy as np
import pytest
from scipy.special import erf

from incline.response.coarse import (COMPONENTS, Contacts, dyads, force_vectors, layer_stress,
                                     stress_at, tn_components, weights)
from incline.response.synthetic import triangular_stack


def _brute(c, pt, pn, w, kind, b, M):
    """Midpoint rule along s of the kernel itself, images summed explicitly."""
    s = (np.arange(M) + 0.5) / M
    out = np.zeros((pt.size, c.size))
    for k in range(c.size):
        st = c.t[k] + s * c.lt[k]; sn = c.n[k] + s * c.ln[k]
        for p in range(pt.size):
            acc = np.zeros(M)
            for img in range(-6, 7):
                dt = pt[p] - st + img * c.L; dn = pn[p] - sn
                if kind == "gauss":
                    acc += np.exp(-(dt ** 2 + dn ** 2) / w ** 2) / (np.pi * w ** 2)
                else:
                    acc += np.exp(-dt ** 2 / w ** 2) / (np.sqrt(np.pi) * w) * (np.abs(dn) < b / 2) / b
            out[p, k] = acc.mean()
    return out


def _random_contacts(rng, n, L):
    ang = rng.uniform(0, 2 * np.pi, n)
    return Contacts(t=rng.uniform(0, L, n), n=rng.uniform(0, 5, n), lt=np.cos(ang), ln=np.sin(ang), L=L)


def test_gauss_weights_match_quadrature():
    rng = np.random.default_rng(0)
    c = _random_contacts(rng, 6, L=7.0)          # L comparable to w: images matter
    pt = rng.uniform(-3, 10, 8); pn = rng.uniform(-2, 7, 8)
    W = weights(c, pt, pn, w=2.5, kernel="gauss")
    # midpoint rule: error <= |l|^2 max|phi''| / (24 M^2), max|phi''| = 2 / (pi w^4)
    M = 4000
    bound = 2 / (np.pi * 2.5 ** 4) / (24 * M ** 2)
    np.testing.assert_allclose(W, _brute(c, pt, pn, 2.5, "gauss", 0, M), rtol=0, atol=bound)


def test_strip_weights_match_quadrature():
    rng = np.random.default_rng(1)
    c = _random_contacts(rng, 6, L=9.0)
    pt = rng.uniform(0, 9, 8); pn = c.n[rng.integers(0, 6, 8)] + rng.uniform(-0.6, 0.6, 8)
    W = weights(c, pt, pn, w=2.0, kernel="strip", b=0.7)
    # the box makes the integrand jump twice: midpoint error <= 2 max(phi) / M
    M = 20000
    bound = 2 * (1 / (np.sqrt(np.pi) * 2.0 * 0.7)) / M
    np.testing.assert_allclose(W, _brute(c, pt, pn, 2.0, "strip", 0.7, M), rtol=0, atol=bound)
    assert (W > 0).sum() >= 4


def test_kernel_normalised_over_a_period_with_images():
    # one contact, L = 3 < w = 6: the integral over a period and over all n is 1 (gauss),
    # and over a period at fixed n inside the segment's n-range it is 1/|ln| (line kernel)
    c = Contacts(t=np.array([2.9]), n=np.array([0.0]), lt=np.array([0.6]), ln=np.array([0.8]), L=3.0)
    w = 6.0
    tt = np.arange(0, 3.0, 3.0 / 64)
    nn = np.arange(-40, 41, 0.25)
    T, N = np.meshgrid(tt, nn)
    W = weights(c, T.ravel(), N.ravel(), w=w, kernel="gauss").reshape(T.shape)
    assert W.sum() * (3.0 / 64) * 0.25 == pytest.approx(1.0, abs=1e-12)
    Wl = weights(c, tt, 0.4, w=w, kernel="strip", b=0.0)
    assert Wl.sum() * (3.0 / 64) == pytest.approx(1 / 0.8, rel=1e-12)


def test_periodic_shift_and_images():
    ds = triangular_stack(6, 5, alpha=10)
    L = ds.attrs["L"]
    pts_t = np.array([0.1, 2.0, 5.5]); pts_n = np.array([1.0, 2.5, 3.0])
    s0 = layer_stress(ds, pts_t, pts_n, w=3.0)
    np.testing.assert_allclose(layer_stress(ds, pts_t + L, pts_n, w=3.0), s0, rtol=1e-12)
    np.testing.assert_allclose(layer_stress(ds, pts_t - 2 * L, pts_n, w=3.0), s0, rtol=1e-12)
    shifted = ds.copy(deep=True)
    shifted["x"] = np.mod(ds.x + L / 3, L)
    np.testing.assert_allclose(layer_stress(shifted, pts_t + L / 3, pts_n, w=3.0), s0, rtol=1e-10)


def test_frame_components_and_signs():
    # sigma_tt = sigma_xx, sigma_nn = sigma_yy, sigma_tn = -sigma_xy, sigma_nt = -sigma_yx
    rng = np.random.default_rng(2)
    x = rng.uniform(0, 10, 4); y = rng.uniform(0, 3, 4)
    c = Contacts.from_arrays(x, y, [0, 1, 2], [1, 2, 3], 10.0, y_surface=5.0)
    fx, fy = rng.normal(size=3), rng.normal(size=3)
    lx = x[[1, 2, 3]] - x[[0, 1, 2]]; lx -= 10 * np.rint(lx / 10); ly = y[[1, 2, 3]] - y[[0, 1, 2]]
    d = dyads(c, *tn_components(fx, fy))
    sim = {"tt": fx * lx, "tn": -fx * ly, "nt": -fy * lx, "nn": fy * ly}
    for k, comp in enumerate(COMPONENTS):
        np.testing.assert_allclose(d[k], sim[comp], rtol=1e-14)
    # repulsive contact: compressive (positive) normal stress along its branch
    fx2, fy2 = force_vectors([0.6], [0.8], [2.0], [0.0])
    rep = Contacts(t=np.array([0.0]), n=np.array([0.0]), lt=np.array([0.6]), ln=np.array([-0.8]), L=50.0)
    s = stress_at(rep, *tn_components(fx2, fy2), 0.3, -0.4, w=1.0)
    assert s[0] > 0 and s[3] > 0


@pytest.fixture(scope="module")
def stack():
    return triangular_stack(12, 40, alpha=20.0)


def _weight_above(ds, n):
    """Weight per unit length of the mobile grains whose centre lies above the plane at depth n
    (zero for planes below the substrate centres, where no contact crosses)."""
    depth = ds.attrs["y_surface"] - ds.y.values
    mob = ds.fixed.values == 0
    n_sub = ds.attrs["y_surface"] - ds.y.values[~mob].max()
    n = np.atleast_1d(n)
    w = np.array([(ds.mass.values[mob] * (depth[mob] < v)).sum() for v in n]) / ds.attrs["L"]
    return np.where(n < n_sub, w, 0.0)


def test_static_stack_line_kernel_is_the_weight_above(stack):
    # planes midway between rows: sigma_nn = weight above * cos(alpha), sigma_tn = * sin(alpha)
    ays = np.unique(np.round(stack.y.values, 9))
    mid = stack.attrs["y_surface"] - 0.5 * (ays[:-1] + ays[1:])
    t = np.linspace(0, stack.attrs["L"], 7)
    T, N = np.meshgrid(t, mid)
    a = np.deg2rad(20.0)
    P = np.broadcast_to(_weight_above(stack, mid)[:, None], T.shape)
    for b in (0.0, 0.5):
        s = layer_stress(stack, T, N, w=3.0, kernel="strip", b=b)
        np.testing.assert_allclose(s[3], P * np.cos(a), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(s[1], P * np.sin(a), rtol=1e-12, atol=1e-12)


def test_static_stack_gauss_kernel_balances_the_weight(stack):
    # the 2D Gaussian field is the weight-above staircase smoothed along n by exp(-n^2/w^2)
    # (and uniform in t: the lattice period 1.1 is far below w): computed with erf
    w = 3.0
    ys = np.unique(np.round(stack.y.values, 9))
    edges = np.sort(stack.attrs["y_surface"] - ys)           # depths of the rows
    Pk = _weight_above(stack, 0.5 * (edges[:-1] + edges[1:]))
    n = np.linspace(-5, stack.attrs["h"] + 5, 23)
    expect = np.array([(Pk * 0.5 * (erf((edges[1:] - v) / w) - erf((edges[:-1] - v) / w))).sum() for v in n])
    a = np.deg2rad(20.0)
    s = layer_stress(stack, np.full_like(n, 3.3), n, w=w)
    np.testing.assert_allclose(s[3], expect * np.cos(a), rtol=1e-9, atol=1e-10)
    np.testing.assert_allclose(s[1], expect * np.sin(a), rtol=1e-9, atol=1e-10)
    # in the bulk, more than 4 w from surface and base, the smoothing error of the linear
    # weight profile is below exp(-16) relative: sigma_nn = weight above the depth * cos(alpha)
    rho = stack.mass.values.sum() / stack.attrs["L"] / (edges[-1] - edges[0])   # per unit depth
    bulk = (n > 4 * w) & (n < stack.attrs["h"] - 4 * w)
    assert bulk.sum() >= 5
    lin = np.interp(n[bulk], 0.5 * (edges[:-1] + edges[1:]), Pk)
    np.testing.assert_allclose(s[3][bulk], lin * np.cos(a), rtol=1e-6)
    assert rho > 0
