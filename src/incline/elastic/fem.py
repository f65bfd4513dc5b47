"""A small finite-element solution of the slab problem, in real space (a check only).

Independent of the Fourier methods of :mod:`.model` and :mod:`.stroh`: plane
displacement elements (9-node biquadratic Lagrange quadrilaterals, 3x3 Gauss points) on a
structured mesh of the strip -W <= t <= W, 0 <= n <= h (h = 1), the rigid rough bottom
and the far ends clamped (u = 0), a point force F0 (sin(theta), cos(theta)) on the surface
node at t = 0, or the consistent nodal forces of a Gaussian traction of width w_F. The compliance is the paper's W_tau (coefficients A..H), inverted. Stresses
are evaluated at the nodes of a horizontal mesh line from each adjacent element and
averaged; their error is O(element size^2) away from the load.

Sign conventions: the solve uses tension-positive stress sigma = C eps; the result is
returned compression positive, like the rest of the package.
"""
from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .model import check_material, compliance_coefficients


def _shape_1d(x):
    """Quadratic Lagrange shape functions on [-1, 1] (nodes -1, 0, 1) and derivatives."""
    x = np.asarray(x, dtype=float)
    N = np.stack([0.5 * x * (x - 1), 1 - x * x, 0.5 * x * (x + 1)], axis=-1)
    dN = np.stack([x - 0.5, -2 * x, x + 0.5], axis=-1)
    return N, dN


def _element_B(xi, eta, ht, hn):
    """(3, 18) strain-displacement matrix (rows eps_nn, eps_tt, gamma_tn) at (xi, eta) of
    an element of size ht x hn; dofs (u_t, u_n) per node, nodes i (t) fastest."""
    Nt, dNt = _shape_1d(xi)
    Nn, dNn = _shape_1d(eta)
    dt = np.outer(Nn, dNt).ravel() * (2 / ht)               # dN/dt, node (j_n, i_t)
    dn = np.outer(dNn, Nt).ravel() * (2 / hn)
    B = np.zeros((3, 18))
    B[0, 1::2] = dn          # eps_nn = d u_n / d n
    B[1, 0::2] = dt          # eps_tt = d u_t / d t
    B[2, 0::2] = dn          # gamma = d u_t / d n + d u_n / d t
    B[2, 1::2] = dt
    return B


def slab_fem(*, tau, R, T, nu21, theta, W=10.0, size=1.0 / 16, w_F=0.0):
    """Solve; return (t_nodes, n_nodes, stress(point) function) -- see :func:`fem_profiles`."""
    check_material(R, T, nu21)
    A_, B_, C_, D_, F_, H_ = compliance_coefficients(tau, R, T, nu21)
    S = np.array([[A_, -C_, 2 * D_], [-C_, B_, 2 * F_], [2 * D_, 2 * F_, 2 * H_]])  # E2 = 1
    Cm = np.linalg.inv(S)
    ne_t = int(round(2 * W / size))
    ne_n = int(round(1.0 / size))
    ht, hn = 2 * W / ne_t, 1.0 / ne_n
    nt, nn = 2 * ne_t + 1, 2 * ne_n + 1                   # nodes per line (with mid nodes)
    g, gw = np.polynomial.legendre.leggauss(3)
    Ke = np.zeros((18, 18))
    for a, wa in zip(g, gw):
        for b, wb in zip(g, gw):
            B = _element_B(a, b, ht, hn)
            Ke += B.T @ Cm @ B * wa * wb * ht * hn / 4
    # connectivity: element (p, q) has nodes (2q + jn, 2p + it), jn, it in 0..2
    p, q = np.meshgrid(np.arange(ne_t), np.arange(ne_n), indexing="ij")
    p, q = p.ravel(), q.ravel()
    local = np.array([(jn, it) for jn in range(3) for it in range(3)])
    nodes = (2 * q[:, None] + local[None, :, 0]) * nt + 2 * p[:, None] + local[None, :, 1]
    dofs = np.empty((len(p), 18), dtype=np.int64)
    dofs[:, 0::2], dofs[:, 1::2] = 2 * nodes, 2 * nodes + 1
    rows = np.repeat(dofs, 18, axis=1).ravel()
    cols = np.tile(dofs, (1, 18)).ravel()
    K = sp.csr_matrix((np.tile(Ke.ravel(), len(p)), (rows, cols)), shape=(2 * nt * nn,) * 2)
    f = np.zeros(2 * nt * nn)
    th = math.radians(theta)
    if w_F > 0:
        # consistent nodal forces of the Gaussian traction along the surface edges
        gx, gwt = np.polynomial.legendre.leggauss(8)
        Nq, _ = _shape_1d(gx)                              # (8, 3)
        weight = np.zeros(nt)
        for pe in range(ne_t):
            tq = -W + (pe + 0.5 * (gx + 1)) * ht
            gq = np.exp(-tq**2 / (2 * w_F**2)) / (math.sqrt(2 * math.pi) * w_F)
            weight[2 * pe:2 * pe + 3] += (Nq * (gq * gwt * ht / 2)[:, None]).sum(0)
        f[0:2 * nt:2], f[1:2 * nt:2] = math.sin(th) * weight, math.cos(th) * weight
    else:
        load = ne_t                                        # surface row, t = 0
        f[2 * load], f[2 * load + 1] = math.sin(th), math.cos(th)
    idx = np.arange(nt * nn).reshape(nn, nt)
    fixed = np.unique(np.r_[idx[-1, :], idx[:, 0], idx[:, -1]])
    free = np.setdiff1d(np.arange(2 * nt * nn), np.r_[2 * fixed, 2 * fixed + 1])
    u = np.zeros_like(f)
    u[free] = spla.spsolve(K[free][:, free].tocsc(), f[free])
    return dict(u=u, Cm=Cm, ht=ht, hn=hn, ne_t=ne_t, ne_n=ne_n, nt=nt, nodes=nodes, dofs=dofs,
                W=W)


def fem_profiles(*, tau, R, T, nu21, theta, depth=1.0, W=10.0, size=1.0 / 16, w_F=0.0):
    """Compression-positive sigma_ij h / F0 (dict nn, tn, tt) on the mesh nodes of the line
    n = depth (which must be a mesh line), with their t positions under key "t"."""
    sol = slab_fem(tau=tau, R=R, T=T, nu21=nu21, theta=theta, W=W, size=size, w_F=w_F)
    ne_n, ne_t, ht, hn = sol["ne_n"], sol["ne_t"], sol["ht"], sol["hn"]
    k = depth * ne_n
    if abs(k - round(k)) > 1e-9:
        raise ValueError("depth must lie on an element boundary of the mesh")
    k = int(round(k))
    rows = [(k - 1, 1.0)] if k == ne_n else ([(k, -1.0)] if k == 0 else [(k - 1, 1.0), (k, -1.0)])
    acc = np.zeros((3, 2 * ne_t + 1))
    cnt = np.zeros(2 * ne_t + 1)
    u = sol["u"]
    for q, eta in rows:                                    # element row and local n coordinate
        for it, xi in enumerate((-1.0, 0.0, 1.0)):
            B = _element_B(xi, eta, ht, hn)
            for pe in range(ne_t):
                e = pe * ne_n + q
                s = sol["Cm"] @ (B @ u[sol["dofs"][e]])
                col = 2 * pe + it
                acc[:, col] += s
                cnt[col] += 1
    s = -acc / cnt                                          # compression positive
    t = -sol["W"] + np.arange(2 * ne_t + 1) * ht / 2
    return {"t": t, "nn": s[0], "tt": s[1], "tn": s[2]}
