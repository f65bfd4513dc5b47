"""An independent, slow reference for the slab response: displacement (Stroh) form.

Used by the tests to check :mod:`incline.elastic.model`, which is built on the Airy stress
function, the paper's root formula and its rotated compliance coefficients. Nothing here
shares those derivations:

* the compliance in the (n, t) frame is obtained by rotating stress and strain tensors
  (2x2 matrices) numerically between the frames, not from the A..H formulas;
* the Fourier-transformed Navier equations are written as the first-order system
  y' = M(q) y for y = (U_n, U_t, S_nn, S_tn) (displacements and the tractions on planes
  n = const), solved with matrix exponentials (scaling and squaring), so roots, their
  degeneracy and the bottom-condition polynomials never appear;
* the rigid bottom is imposed as U_n = U_t = 0 itself, not through its t-derivatives.

The solutions that vanish at the bottom are propagated up from n = h in sub-layers with
re-orthonormalization (a standard stabilized shooting), so it stays accurate at large q h
for any anisotropy; it is slow (one 4x4 expm per node and QR per sub-layer).
"""
from __future__ import annotations

import math

import numpy as np

STEP_GROWTH = 8.0


def expm(A):
    """Batched matrix exponential of (K, n, n) by scaling and squaring a Taylor series
    (||A / 2^s|| <= 1/2, 18 terms: truncation < 1e-19). Plain numpy (einsum), no BLAS
    threads: scipy's expm was 100x slower on a busy two-core machine."""
    A = np.asarray(A)
    norm = np.abs(A).sum(axis=-2).max(axis=-1)                    # 1-norm per matrix
    s = np.maximum(0, np.ceil(np.log2(np.maximum(norm, 1e-300) / 0.5))).astype(int)
    X = A / (2.0 ** s)[:, None, None]
    eye = np.broadcast_to(np.eye(A.shape[-1], dtype=A.dtype), A.shape)
    term, E = eye.copy(), eye.copy()
    for k in range(1, 19):
        term = np.einsum("kij,kjl->kil", term, X) / k
        E = E + term
    for j in range(int(s.max(initial=0))):
        sq = j < s
        E[sq] = np.einsum("kij,kjl->kil", E[sq], E[sq])
    return E


def stiffness_nt(tau, R, T, nu21):
    """Stiffness (E2 = 1) in Voigt order (nn, tt, tn) with engineering shear strain."""
    E1, E2 = 1.0 / T, 1.0
    nu12 = nu21 / T
    G = E2 / (2.0 * (R + nu21))
    a = math.radians(tau)
    # rows: stiff axis 1 and soft axis 2, components on (n_hat, t_hat)
    Q = np.array([[math.cos(a), math.sin(a)], [-math.sin(a), math.cos(a)]])

    def strain_of(stress_nt):
        s12 = Q @ stress_nt @ Q.T                      # stress in the (1, 2) frame
        e11 = s12[0, 0] / E1 - nu21 / E2 * s12[1, 1]
        e22 = -nu12 / E1 * s12[0, 0] + s12[1, 1] / E2
        e12 = s12[0, 1] / (2.0 * G)
        e = np.array([[e11, e12], [e12, e22]])
        return Q.T @ e @ Q                              # back to (n, t)

    S = np.empty((3, 3))
    basis = [np.array([[1.0, 0], [0, 0]]), np.array([[0, 0], [0, 1.0]]),
             np.array([[0, 1.0], [1.0, 0]])]
    for j, sig in enumerate(basis):
        e = strain_of(sig)
        S[:, j] = [e[0, 0], e[1, 1], 2.0 * e[0, 1]]
    return np.linalg.inv(S)


def system_matrix(Cm, kappa):
    """M(q h) of y' = M y (h = 1), y = (U_n, U_t, S_nn, S_tn), e^{i q t} dependence."""
    K = np.array([[Cm[0, 0], Cm[0, 2]], [Cm[2, 0], Cm[2, 2]]])
    Ki = np.linalg.inv(K)
    c = np.array([Cm[0, 1], Cm[2, 1]])
    M = np.zeros((len(kappa), 4, 4), dtype=complex)
    ik = 1j * np.asarray(kappa)
    # [U_n', gamma] = Ki ([S_nn, S_tn] - i k U_t c)
    dun = np.zeros((len(kappa), 4), dtype=complex)
    gam = np.zeros((len(kappa), 4), dtype=complex)
    dun[:, 2], dun[:, 3] = Ki[0, 0], Ki[0, 1]
    dun[:, 1] = -ik * (Ki[0, 0] * c[0] + Ki[0, 1] * c[1])
    gam[:, 2], gam[:, 3] = Ki[1, 0], Ki[1, 1]
    gam[:, 1] = -ik * (Ki[1, 0] * c[0] + Ki[1, 1] * c[1])
    M[:, 0, :] = dun
    M[:, 1, :] = gam
    M[:, 1, 0] -= ik                                    # U_t' = gamma - i k U_n
    stt = Cm[1, 0] * dun + Cm[1, 2] * gam
    stt[:, 1] += Cm[1, 1] * ik
    M[:, 2, 3] = -ik                                    # S_nn' = -i k S_tn
    M[:, 3, :] = -ik[:, None] * stt                     # S_tn' = -i k s_tt
    return M, stt


def _steps(length, kappa, speed):
    """Number of sub-layers so that one step grows a mode by at most e^STEP_GROWTH."""
    return max(1, int(math.ceil(length * float(np.max(kappa)) * speed / STEP_GROWTH)))


def transfer_reference(tau, R, T, nu21, kappa, depth):
    """(3, K, 2) Fourier amplitudes (nn, tn, tt) x (unit normal, unit tangential load).

    The two-dimensional space of solutions with U = 0 at the bottom is carried up to the
    surface through sub-layers, re-orthonormalized (QR) after each, so that no step
    amplifies rounding by more than e^STEP_GROWTH; the surface load then fixes the
    combination, and the stored triangular factors carry it back down to `depth`.
    """
    kappa = np.asarray(kappa, dtype=float)
    Cm = stiffness_nt(tau, R, T, nu21)
    M, stt = system_matrix(Cm, kappa)
    speed = float(np.max(np.abs(np.linalg.eigvals(M[-1])))) / max(kappa[-1], 1e-300)
    K = len(kappa)
    Z = np.zeros((K, 4, 2), dtype=complex)
    Z[:, 2, 0] = Z[:, 3, 1] = 1.0                    # U = 0, tractions free at n = h
    Rs = []
    at_depth = Z
    legs = [(1.0 - depth, True), (depth, False)]     # bottom -> depth, depth -> surface
    for length, below in legs:
        if length <= 0:
            continue
        n = _steps(length, kappa, speed)
        E = expm(-M * (length / n))
        for _ in range(n):
            Z, Rk = np.linalg.qr(np.einsum("kij,kjl->kil", E, Z))
            if not below:
                Rs.append(Rk)
        if below:
            at_depth = Z
    if depth >= 1.0:
        at_depth = np.zeros((K, 4, 2), dtype=complex)
        at_depth[:, 2, 0] = at_depth[:, 3, 1] = 1.0
    c = np.linalg.solve(Z[:, 2:, :], np.broadcast_to(np.eye(2), (K, 2, 2)))
    for Rk in reversed(Rs):                           # back from the surface to depth
        c = np.linalg.solve(Rk, c)
    y = at_depth @ c                                  # (K, 4, 2)
    out = np.empty((3, K, 2), dtype=complex)
    out[0] = y[:, 2, :]
    out[1] = y[:, 3, :]
    out[2] = np.einsum("kj,kjl->kl", stt, y)
    return out


def profiles_reference(t_over_h, *, tau, R, T, nu21, theta, depth=1.0, kmax=None,
                       n_nodes=4000):
    """sigma_ij h / F0 (dict nn, tn, tt) by the Stroh system and a dense Gauss rule."""
    t = np.asarray(t_over_h, dtype=float)
    if kmax is None:
        kmax = 45.0 / depth
    x, w = np.polynomial.legendre.leggauss(40)
    n_pan = max(1, n_nodes // 40)
    edges = np.linspace(0.0, kmax, n_pan + 1)
    half = 0.5 * np.diff(edges)
    nodes = ((edges[:-1] + half)[:, None] + half[:, None] * x).ravel()
    weights = (half[:, None] * w).ravel()
    beta = transfer_reference(tau, R, T, nu21, nodes, depth)
    th = math.radians(theta)
    b = math.cos(th) * beta[:, :, 0] + math.sin(th) * beta[:, :, 1]
    prof = np.einsum("ck,kt->ct", b * weights / np.pi, np.exp(1j * np.outer(nodes, t.ravel())))
    return {c: prof[i].real.reshape(t.shape) for i, c in enumerate(("nn", "tn", "tt"))}
