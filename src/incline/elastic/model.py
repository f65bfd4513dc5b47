"""Stress response of a 2D orthotropic slab to a localized surface force.

The model of the paper's appendix ("Orthotropic elastic response"): a slab of thickness h,
free surface at n = 0, rigid rough bottom (u_t = u_n = 0) at n = h, a force
F0 (sin(theta) t_hat + cos(theta) n_hat) at t = 0 on the surface, compression positive
(docs/conventions.md). The material is given by the paper's five dimensionless numbers
(tau, R, T, nu21, theta), Eqs. defA..defH and defTandR.

Method (written out in docs/elastic.md):

* Airy stress function, Fourier modes e^{i q t + i Y q n}: sigma_nn = b, sigma_tn = -Y b,
  sigma_tt = Y^2 b (Eqs. SGsnn..SGstn). Compatibility with the compliance W_tau gives the
  quartic  B Y^4 - 4 F Y^3 + 2 (H - C) Y^2 - 4 D Y + A = 0, whose roots are the paper's
  X_k (X^4 + 2 R X^2 + T = 0, Eq. defXk) carried to the (n, t) frame by the Moebius map
  Y = (X cos tau - sin tau) / (cos tau + X sin tau).
* For q > 0 two roots Y1, Y2 (upper half plane) decay away from the surface and their
  conjugates away from the bottom. The decaying pair is anchored at n = 0, the other at
  n = h, so that every entry of the 4x4 boundary system (Eqs. TopBC2, BotBC2t, BotBC2n)
  has modulus <= O(1): no overflow and no cancellation at large q h.
* Within each pair the modes are combined into the basis {f(Y1), [f(Y2) - f(Y1)] /
  (Y2 - Y1)} (a divided difference), evaluated without cancellation (polynomial
  divided differences in closed form, expm1 for the exponential). It spans the same
  solutions when Y1 != Y2 and tends continuously to {f, df/dY} (the n e^{i Y q n}
  solution) at the double root R^2 = T (which contains isotropy R = T = 1).
* Fields are real, so b(-q) = conj(b(q)) and sigma = (1/pi) Re int_0^inf ... (with the
  paper's s(q) = exp(-w_F^2 q^2 / 2) / (2 pi) over q in (-inf, inf)). The q integral uses
  composite 16-point Gauss-Legendre panels, chosen from the decay rate of the slowest mode
  at the requested depth and the largest phase rate, so the error is below about 1e-10 of
  the peak (see docs/elastic.md); at most MAX_PANELS panels.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

COMPONENTS = ("nn", "tn", "tt")

# Quadrature policy (see module docstring and docs/elastic.md).
GL_ORDER = 16           # nodes per panel
PANEL_PHASE = 12.0      # largest phase / decay change across one panel (radians)
DECAY_CUTOFF = 40.0     # integrate up to q h where the slowest mode is e^-DECAY_CUTOFF
MIN_PANELS = 6
MAX_PANELS = 2048
CHUNK = 1 << 22          # largest (nodes x points) phase block held in memory

_GL_X, _GL_W = np.polynomial.legendre.leggauss(GL_ORDER)


def check_material(R, T, nu21):
    """Raise ValueError naming the violated condition if (R, T, nu21) is not a material.

    With E1 as the unit: E2 = T E1, nu12 = nu21 / T, G = E2 / (2 (R + nu21)) (Eq.
    defTandR). Positive energy needs E2 > 0 (T > 0), G > 0 (R + nu21 > 0) and
    1 - nu12 nu21 > 0 (nu21^2 < T); E1 > 0 is the unit.
    """
    for name, v in (("R", R), ("T", T), ("nu21", nu21)):
        if not np.isfinite(v):
            raise ValueError(f"invalid material: {name} = {v!r} is not finite")
    if not T > 0:
        raise ValueError(f"invalid material: E2/E1 = T must be positive (T = {T})")
    if not R + nu21 > 0:
        raise ValueError("invalid material: G must be positive, i.e. R + nu21 > 0 "
                         f"(R = {R}, nu21 = {nu21})")
    if not nu21 * nu21 < T:
        raise ValueError("invalid material: 1 - nu12 nu21 must be positive, i.e. "
                         f"nu21^2 < T (nu21 = {nu21}, T = {T})")


def compliance_coefficients(tau, R, T, nu21):
    """The paper's A, B, C, D, F, H (Eqs. defA..defH) of W_tau = (1/E2) [[A, -C, 2D],
    [-C, B, 2F], [D, F, H]] acting on (sigma_nn, sigma_tt, sigma_tn); tau in degrees."""
    t = math.radians(tau)
    c, s = math.cos(t), math.sin(t)
    c2, s2 = c * c, s * s
    A = T * c2 * c2 + s2 * s2 + 2 * R * c2 * s2
    B = c2 * c2 + T * s2 * s2 + 2 * R * c2 * s2
    C = nu21 + c2 * s2 * (2 * R - 1 - T)
    D = c * s * ((s2 - c2) * R + c2 * (1 + T) - 1)
    F = c * s * ((c2 - s2) * R + s2 * (1 + T) - 1)
    H = nu21 - 2 * c2 * s2 * (2 * R - 1 - T) + R
    return A, B, C, D, F, H


def _upper_sqrt(z):
    r = np.sqrt(complex(z))
    return r if r.imag >= 0 else -r


def characteristic_roots(tau, R, T):
    """The two roots Y1, Y2 in the upper half plane (Im Y1 <= Im Y2) of the quartic of
    the module docstring; the other two are their conjugates. tau in degrees."""
    d = np.sqrt(complex(R * R - T))
    X = [_upper_sqrt(-R + d), _upper_sqrt(-R - d)]
    t = math.radians(tau)
    c, s = math.cos(t), math.sin(t)
    Y = [(x * c - s) / (c + x * s) for x in X]
    Y.sort(key=lambda y: y.imag)
    return Y[0], Y[1]


@dataclass(frozen=True)
class Slab:
    """A valid material, ready to evaluate: roots and the polynomial of each row."""
    tau: float
    R: float
    T: float
    nu21: float
    Y1: complex
    Y2: complex
    # per polynomial (rows: nn, tn, tt, bottom-t, bottom-n): value at Y1 and the
    # divided difference [P(Y2) - P(Y1)] / (Y2 - Y1), for the pair anchored at n = 0.
    P1: np.ndarray
    DP: np.ndarray

    @property
    def decay(self) -> float:
        """Smallest decay rate Im Y (per unit q n) of the four modes."""
        return self.Y1.imag

    @property
    def ymax(self) -> float:
        return max(abs(self.Y1), abs(self.Y2))


def make_slab(tau, R, T, nu21) -> Slab:
    """Validate the material and precompute what does not depend on q or n."""
    tau, R, T, nu21 = float(tau), float(R), float(T), float(nu21)
    if not np.isfinite(tau):
        raise ValueError(f"tau = {tau!r} is not finite")
    check_material(R, T, nu21)
    A, B, C, D, F, H = compliance_coefficients(tau, R, T, nu21)
    y1, y2 = characteristic_roots(tau, R, T)
    s1, s2 = y1 + y2, y1 * y1 + y1 * y2 + y2 * y2   # divided differences of Y^2, Y^3
    P1 = np.array([
        1.0,                                          # sigma_nn
        -y1,                                          # sigma_tn
        y1 * y1,                                      # sigma_tt
        -C - 2 * F * y1 + B * y1 ** 2,                # u_tt = 0 at the bottom (BotBC2t)
        2 * D + (C - 2 * H) * y1 + 4 * F * y1 ** 2 - B * y1 ** 3,   # (BotBC2n)
    ], dtype=complex)
    DP = np.array([
        0.0,
        -1.0,
        s1,
        -2 * F + B * s1,
        (C - 2 * H) + 4 * F * s1 - B * s2,
    ], dtype=complex)
    return Slab(tau, R, T, nu21, y1, y2, P1, DP)


def _phi1(z):
    """expm1(z) / z, continuous at 0."""
    out = np.ones_like(z)
    big = np.abs(z) > 1e-8
    out[big] = np.expm1(z[big]) / z[big]
    small = ~big
    out[small] = 1.0 + 0.5 * z[small]
    return out


def _pair_values(slab: Slab, kappa, xi, anchor):
    """Basis values of one mode pair at depths xi (units of h) for each q h in kappa.

    Returns (5, len(xi), len(kappa), 2): for each row polynomial P (nn, tn, tt, bottom-t,
    bottom-n) the values of P(Y1) e^{i Y1 w} and [P(Y2) e^{i Y2 w} - P(Y1) e^{i Y1 w}] /
    (Y2 - Y1), with w = kappa (xi - anchor); anchor 0 uses Y1, Y2, anchor 1 their
    conjugates. With Im Y1 <= Im Y2 every factor has modulus <= 1 (times |w|).
    """
    y1, y2, P1, DP = slab.Y1, slab.Y2, slab.P1, slab.DP
    if anchor:
        y1, y2, P1, DP = np.conj(y1), np.conj(y2), np.conj(P1), np.conj(DP)
    w = 1j * np.outer(np.asarray(xi, dtype=float) - anchor, kappa)      # (D, K)
    e1 = np.exp(w * y1)
    z = w * (y2 - y1)
    e2 = e1 * np.exp(z)
    dde = e1 * w * _phi1(z)            # [e2 - e1] / (y2 - y1), no cancellation
    out = np.empty((5,) + w.shape + (2,), dtype=complex)
    out[..., 0] = P1[:, None, None] * e1
    out[..., 1] = DP[:, None, None] * e2 + P1[:, None, None] * dde
    return out


def _solve2(a, b):
    """Batched a^-1 b for (K, 2, 2) a and (K, 2, m) b (explicit inverse)."""
    det = a[:, 0, 0] * a[:, 1, 1] - a[:, 0, 1] * a[:, 1, 0]
    inv = np.empty_like(a)
    inv[:, 0, 0], inv[:, 1, 1] = a[:, 1, 1], a[:, 0, 0]
    inv[:, 0, 1], inv[:, 1, 0] = -a[:, 0, 1], -a[:, 1, 0]
    return (inv / det[:, None, None]) @ b


def transfer(slab: Slab, kappa, depth):
    """Fourier amplitudes beta(q h) of the three stress components at depth (units of h).

    Returns (3, len(kappa), 2) complex: components nn, tn, tt; last axis the unit normal
    load (sigma_nn = 1, sigma_tn = 0 at the surface) and the unit tangential load. The
    profile is sigma h / F0 = (1/pi) Re int_0^inf beta(k) s_hat(k) e^{i k t/h} dk with
    s_hat = 1 for a point force.

    The 4x4 system [[A, B], [C, D]] (rows: surface nn, tn; bottom u_tt, u_t,n; columns:
    surface pair, bottom pair) is solved by blocks: D (bottom conditions on the bottom
    pair) is a constant, invertible 2x2; A (surface tractions of the surface pair) is
    [[1, 0], [-Y1, -1]]; B and C are O(e^{-Im Y q h}). Then x_top solves
    (A - B D^-1 C) x_top = e and x_bot = -D^-1 C x_top.
    """
    kappa = np.asarray(kappa, dtype=float)
    depths = (0.0, 1.0, float(depth))
    top = _pair_values(slab, kappa, depths, 0)       # (5, 3, K, 2)
    bot = _pair_values(slab, kappa, depths, 1)
    A = top[0:2, 0].transpose(1, 0, 2)               # (K, 2, 2): rows nn, tn at n = 0
    B = bot[0:2, 0].transpose(1, 0, 2)
    C = top[3:5, 1].transpose(1, 0, 2)               # rows bottom-t, bottom-n at n = h
    D = bot[3:5, 1].transpose(1, 0, 2)
    DiC = _solve2(D, C)                              # (K, 2, 2)
    S = A - B @ DiC
    eye = np.broadcast_to(np.eye(2, dtype=complex), (len(kappa), 2, 2))
    xt = _solve2(S, eye)                             # (K, 2, 2): loads in columns
    xb = -(DiC @ xt)
    # (3, K, 1, 2) @ (K, 2, 2): stacked 2x2 products (matmul: no BLAS threads at this size)
    return (top[0:3, 2][:, :, None, :] @ xt[None] + bot[0:3, 2][:, :, None, :] @ xb[None])[:, :, 0, :]


def quadrature(slab: Slab, depth, t_max, w_F=0.0):
    """Nodes and weights in q h for the profiles at `depth` out to |t/h| <= t_max."""
    rate = slab.decay * depth
    kmax = DECAY_CUTOFF / rate
    if w_F > 0:
        kmax = min(kmax, math.sqrt(2 * DECAY_CUTOFF) / w_F)
    omega = t_max + slab.ymax + rate
    n = int(min(MAX_PANELS, max(MIN_PANELS, math.ceil(kmax * omega / PANEL_PHASE))))
    edges = np.linspace(0.0, kmax, n + 1)
    half = 0.5 * (edges[1] - edges[0])
    mid = 0.5 * (edges[1:] + edges[:-1])
    nodes = (mid[:, None] + half * _GL_X[None, :]).ravel()
    weights = np.tile(half * _GL_W, n)
    return nodes, weights


def unit_profiles(slab: Slab, t_over_h, depth, w_F=0.0, nodes=None, weights=None):
    """Profiles (3, 2, len(t)) for the unit normal and unit tangential loads."""
    t = np.asarray(t_over_h, dtype=float).ravel()
    if nodes is None:
        t_max = float(np.max(np.abs(t))) if t.size else 0.0
        nodes, weights = quadrature(slab, depth, t_max, w_F)
    beta = transfer(slab, nodes, depth)                     # (3, K, 2)
    w = weights * (np.exp(-0.5 * (w_F * nodes) ** 2) if w_F > 0 else 1.0) / np.pi
    bw = (beta * w[None, :, None]).transpose(0, 2, 1).reshape(6, -1)   # (6, K)
    br, bi = np.ascontiguousarray(bw.real), np.ascontiguousarray(bw.imag)
    out = np.empty((6, t.size))
    step = max(1, CHUNK // max(1, len(nodes)))
    for i in range(0, t.size, step):
        x = np.outer(nodes, t[i:i + step])                             # (K, chunk)
        # Re(b e^{ix}); einsum rather than matmul: no BLAS threads (they contend
        # with the other processes of a busy machine and were 10x slower here)
        out[:, i:i + step] = (np.einsum("ck,kt->ct", br, np.cos(x))
                              - np.einsum("ck,kt->ct", bi, np.sin(x)))
    return out.reshape(3, 2, t.size)


def _check_angles_depth(theta, depth, w_F):
    if not np.isfinite(theta) or not -90.0 <= theta <= 90.0:
        raise ValueError(f"theta = {theta!r} must be in [-90, 90] degrees")
    if not np.isfinite(depth) or not 0.0 < depth <= 1.0:
        raise ValueError(f"depth = {depth!r} must be in (0, 1] (units of h)")
    if not np.isfinite(w_F) or w_F < 0:
        raise ValueError(f"w_F = {w_F!r} must be >= 0 (units of h)")


def response_profiles(t_over_h, *, tau, R, T, nu21, theta, depth=1.0, w_F=0.0):
    """Stress response sigma_ij h / F0 of the orthotropic slab at depth n = depth h.

    Parameters
    ----------
    t_over_h : array_like, any shape
        Tangential positions t / h, measured from the load point.
    tau : float
        Angle (degrees) from +n to the stiff axis 1, positive towards +t.
    R, T, nu21 : float
        The paper's dimensionless material numbers (Eq. defTandR); see :func:`moduli`.
    theta : float
        Angle (degrees, in [-90, 90]) of the force from +n, positive towards +t.
    depth : float
        Depth in units of h, in (0, 1]; 1 is the rigid bottom.
    w_F : float
        Width (units of h) of a Gaussian load; 0 is a point force.

    Returns
    -------
    dict with keys "nn", "tn", "tt": arrays of the shape of `t_over_h`, compression
    positive. Raises ValueError for an invalid material or out-of-range arguments.
    """
    theta, depth, w_F = float(theta), float(depth), float(w_F)
    _check_angles_depth(theta, depth, w_F)
    slab = make_slab(tau, R, T, nu21)
    t = np.asarray(t_over_h, dtype=float)
    if not np.all(np.isfinite(t)):
        raise ValueError("t_over_h must be finite")
    u = unit_profiles(slab, t.ravel(), depth, w_F)
    th = math.radians(theta)
    prof = math.cos(th) * u[:, 0, :] + math.sin(th) * u[:, 1, :]
    return {c: prof[i].reshape(t.shape) for i, c in enumerate(COMPONENTS)}
