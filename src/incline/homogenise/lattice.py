"""Layers cut from a rhombic lattice of identical touching discs, at a known orientation,
and the lattice's elastic tensor in closed form (known answers for the direct tensor and
for the chain layer -> respond -> profiles -> fit).

Lattice (unrotated, simulation frame): discs of diameter d = 1 at ``i a1 + j a2`` with
``a1 = (2 d sin(beta), 0)``, ``a2 = (d sin(beta), d cos(beta))``; each disc touches four
neighbours, at ``+-b1 = +-a2`` and ``+-b2 = +-(a2 - a1)``, i.e. at ``+-beta`` from the
vertical (``30 < beta < 80`` degrees, so that the horizontal neighbours at ``|a1| > d`` do
not touch; ``beta = 30`` is the triangular lattice). With ``kt < kn`` the vertical is the
stiff axis for ``beta < 45`` and the soft one for ``beta > 45``. Contacts carry no force (``fn = ft = 0``: touching, unstressed): the tangent
stiffness is that of the springs alone.

Orientation: the lattice is rotated counter-clockwise (from +x towards +y) by
``gamma = -atan2(v_y, v_x)`` where ``v = p a1 + q a2``, so that the lattice vector v lies
along +x and the layer is periodic with ``L = m |v|``. A direction at angle ``psi`` from
+y... in the analysis frame (``t = x``, ``n = -y``): the vertical ``-y`` of the unrotated
lattice becomes ``sin(gamma) t_hat + cos(gamma) n_hat``, i.e. the axis at ``tau = gamma``
from +n towards +t (docs/conventions.md).

Elastic tensor (:func:`rhombic_stiffness`): one disc per cell, cell area ``|a1 x a2|``;
under a homogeneous strain the translations are affine (every disc is a centre of
inversion of the lattice) and all discs take the same rotation phi; per contact
``delta_n = n . eps b``, ``xi = t . eps b - d phi`` (t = (-n_y, n_x)), energy
``kn delta_n^2 / 2 + kt xi^2 / 2``; minimising over phi gives
``d phi = (xi1 + xi2) / 2`` of the two contacts of a cell, and

    W = (1 / A) [ kn/2 sum_b (n_b . eps b)^2 + kt/4 (t_1 . eps b1 - t_2 . eps b2)^2 ] ,

whose Hessian in ``(eps_xx, eps_yy, gamma_xy)`` is the stiffness.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

from ..layer import make_layer_dataset


def _basis(beta):
    b = math.radians(beta)
    return np.array([2 * math.sin(b), 0.0]), np.array([math.sin(b), math.cos(b)])


def lattice_angle(beta, p, q):
    """gamma (degrees): the rotation that brings ``p a1 + q a2`` onto +x (module docstring)."""
    a1, a2 = _basis(beta)
    v = p * a1 + q * a2
    return -math.degrees(math.atan2(v[1], v[0]))


def rhombic_layer(beta=36.0, p=1, q=0, *, m=20, thickness=18.0, fixed_thickness=1.2,
                  kn=1000.0, kt=500.0, mu=0.5, dilution=0.0, seed=0, prep="lattice"):
    """A static Layer dataset cut from the rotated rhombic lattice (module docstring):
    sites with ``0 <= y < thickness`` (<d>), ``x`` periodic with ``L = m |p a1 + q a2|``;
    the sites with ``y < fixed_thickness`` are the substrate. ``dilution``: fraction of the
    contacts removed at random (``seed``), keeping at least 3 per mobile disc.
    Attributes add ``lattice_beta``, ``lattice_gamma`` (= the stiff or soft axis tau)."""
    if not 30 < beta < 80:
        raise ValueError(f"beta must lie in (30, 80) degrees, got {beta}")
    a1, a2 = _basis(beta)
    v = p * a1 + q * a2
    lv = float(np.hypot(*v))
    if lv < 0.5:
        raise ValueError(f"(p, q) = ({p}, {q}) is not a lattice direction")
    gamma = lattice_angle(beta, p, q)
    g = math.radians(gamma)
    Rm = np.array([[math.cos(g), -math.sin(g)], [math.sin(g), math.cos(g)]])
    A1, A2 = Rm @ a1, Rm @ a2
    L = m * lv
    # enumerate enough lattice points to cover [0, L) x [0, thickness)
    span = int(math.ceil((L + thickness) / min(np.hypot(*A1), np.hypot(*A2), 0.5))) + 4
    span = min(span, 4000)
    ii, jj = np.meshgrid(np.arange(-span, span + 1), np.arange(-span, span + 1), indexing="ij")
    P = ii.ravel()[:, None] * A1 + jj.ravel()[:, None] * A2
    sel = (P[:, 1] >= -1e-9) & (P[:, 1] < thickness) & (P[:, 0] >= -1e-9) & (P[:, 0] < L - 1e-9)
    P = P[sel]
    key = np.round(np.column_stack([np.mod(P[:, 0], L), P[:, 1]]) * 1e6).astype(np.int64)
    _, first = np.unique(key, axis=0, return_index=True)
    P = P[np.sort(first)]
    x = np.mod(P[:, 0], L); y = np.maximum(P[:, 1], 0.0)
    order = np.lexsort((x, y))
    x, y = x[order], y[order]
    N = x.size
    tree = cKDTree(np.column_stack([x, y]), boxsize=[L, 10 * (thickness + 2)])
    pairs = tree.query_pairs(1.0 + 1e-6, output_type="ndarray")
    ci, cj = pairs[:, 0].astype(np.int64), pairs[:, 1].astype(np.int64)
    fixed = (y < fixed_thickness).astype(np.int8)
    keep = ~((fixed[ci] == 1) & (fixed[cj] == 1))
    ci, cj = ci[keep], cj[keep]
    if dilution > 0:
        rng = np.random.default_rng(seed)
        deg = np.bincount(np.r_[ci, cj], minlength=N)
        order_c = rng.permutation(ci.size)
        target = int(round(dilution * ci.size))
        drop = np.zeros(ci.size, bool)
        removed = 0
        for c in order_c:
            if removed >= target:
                break
            a, b = ci[c], cj[c]
            if (fixed[a] or deg[a] > 3) and (fixed[b] or deg[b] > 3):
                drop[c] = True; deg[a] -= 1; deg[b] -= 1; removed += 1
        ci, cj = ci[~drop], cj[~drop]
    lx = x[cj] - x[ci]; lx -= L * np.rint(lx / L)
    ly = y[cj] - y[ci]
    d = np.hypot(lx, ly)
    z = np.zeros(ci.size)
    return make_layer_dataset(x, y, np.full(N, 0.5), np.ones(N), fixed, ci, cj, lx / d, ly / d,
                              z, z, alpha=0.0, mu=mu, kn=kn, kt=kt, L=L, dt=1e-3, seed=seed,
                              prep=prep, outcome="static", lattice_beta=float(beta),
                              lattice_gamma=float(gamma), lattice_p=int(p), lattice_q=int(q),
                              lattice_dilution=float(dilution))


def rhombic_stiffness(beta=36.0, gamma=0.0, *, kn=1000.0, kt=500.0):
    """Stiffness of the (undiluted) lattice rotated by gamma, simulation frame, Voigt
    ``(xx, yy, xy)`` with engineering shear, tension positive (module docstring)."""
    a1, a2 = _basis(beta)
    g = math.radians(gamma)
    Rm = np.array([[math.cos(g), -math.sin(g)], [math.sin(g), math.cos(g)]])
    A1, A2 = Rm @ a1, Rm @ a2
    area = abs(A1[0] * A2[1] - A1[1] * A2[0])
    bs = [A2, A2 - A1]

    def lin(b):
        """(n . eps b) and (t . eps b) as linear forms on (e_xx, e_yy, g_xy)."""
        n = b / np.hypot(*b)
        t = np.array([-n[1], n[0]])
        # eps b = (e_xx b_x + g/2 b_y, g/2 b_x + e_yy b_y)
        def form(u):
            return np.array([u[0] * b[0], u[1] * b[1], 0.5 * (u[0] * b[1] + u[1] * b[0])])
        return form(n), form(t)

    (n1, t1), (n2, t2) = lin(bs[0]), lin(bs[1])
    dt = t1 - t2
    # both contacts of a cell run from the same disc: xi_k = s_k - d phi with s_k = t_k.eps b_k;
    # minimising kt/2 (xi_1^2 + xi_2^2) over phi leaves kt/4 (s_1 - s_2)^2
    H = kn * (np.outer(n1, n1) + np.outer(n2, n2)) + 0.5 * kt * np.outer(dt, dt)
    return H / area
