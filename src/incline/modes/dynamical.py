"""The dynamical matrix ``M^-1/2 K M^-1/2`` of a static layer's contact network.

Degrees of freedom: ``(u_x, u_y, phi)`` of every mobile grain with at least one contact, in
the simulation frame (docs/conventions.md), in that order grain after grain; substrate grains
do not move; mobile grains without contact (rattlers) are left out and counted. Masses: ``m``
on both translations, the moment of inertia ``I = m R^2 / 2`` (a uniform disc) on the
rotation.

K is the tangent stiffness of :class:`incline.response.linear.LinearResponse` (normal and
tangential springs, the geometric terms of the prestress ``-(fn/|l|) a_t a_t^T +
(ft/|l|) a_n a_t^T``), assembled with every contact sticking. Two contact rules:

* ``sticking``: every contact as it is;
* ``sliding``: the tangential spring ``kt a_xi a_xi^T`` of each quasi-sliding contact
  (mobilisation ``|ft| / (mu fn) >= 1 - EPSILON``, the micro analysis's epsilon) removed;
  nothing else changes (no Coulomb-cone term: the contact slides freely at fixed ft).

The ``ft`` geometric term makes K slightly non-symmetric; the modes are those of its
symmetric part ``(K + K^T)/2`` and the relative size of the antisymmetric part is reported
(``asymmetry``).

``LinearResponse`` keeps only the mobile grains whose contact cluster reaches the substrate.
To cover every mobile grain with contacts (clusters that do not touch the substrate, and a
free periodic assembly with no substrate at all), each such cluster is tied to one ghost
substrate grain by a contact without force (``fn = ft = 0``, no geometric term); that
contact's spring block, ``kn a_n a_n^T + kt a_xi a_xi^T`` on one grain, is subtracted again.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import xarray as xr
from scipy.sparse.csgraph import connected_components

from ..cli import InputError  # bad user input: one line, exit status 2
from ..layer import validate_layer
from ..response.linear import LinearResponse
from . import defaults

_FIELDS = ("x", "y", "radius", "mass", "nx", "ny", "fn", "ft")
_NEVER_SLIDING = -1.0   # eps of LinearResponse for which no contact counts as sliding


def check_layer(ds: xr.Dataset, *, require_static=True) -> None:
    """Raise :class:`InputError` naming the field when ``ds`` is not a static Layer with
    contacts and finite grain and contact fields."""
    try:
        validate_layer(ds, require_static=require_static)
    except ValueError as exc:
        raise InputError(str(exc)) from None
    for name in _FIELDS:
        v = np.asarray(ds[name].values, float)
        if not np.isfinite(v).all():
            raise InputError(f"layer field {name!r} has {int((~np.isfinite(v)).sum())} "
                             "non-finite (NaN or inf) values; every value must be finite")
    for name in ("radius", "mass"):
        if (ds[name].values <= 0).any():
            raise InputError(f"layer field {name!r} must be > 0 for every grain")
    for name in ("kn", "kt", "mu", "L"):
        v = float(ds.attrs[name])
        if not np.isfinite(v) or v < 0 or (name in ("kn", "L") and v == 0):
            raise InputError(f"layer attribute {name!r} = {v} must be finite and "
                             f"{'> 0' if name in ('kn', 'L') else '>= 0'}")
    fixed = ds["fixed"].values.astype(bool)
    ci, cj = ds["contact_i"].values, ds["contact_j"].values
    N = fixed.size
    if ci.size and (min(ci.min(), cj.min()) < 0 or max(ci.max(), cj.max()) >= N):
        raise InputError(f"contact_i / contact_j must index grains in [0, {N - 1}]")
    if not (~(fixed[ci] & fixed[cj])).any():
        raise InputError("layer has no contact on a mobile grain: no contact network to "
                         "vibrate (contact dimension empty or substrate-only)")


def _a_vectors(nx, ny, Ri, Rj):
    """a_n and a_xi (C, 6) over (u_i, phi_i, u_j, phi_j), as in response.linear."""
    z = np.zeros(nx.size)
    a_n = np.column_stack([-nx, -ny, z, nx, ny, z])
    a_xi = np.column_stack([ny, -nx, -Ri, -ny, nx, -Rj])
    return a_n, a_xi


def _outer_sum(dof_of, i, j, vecs, weights, n):
    """Sparse sum over contacts of ``w a a^T`` on the dofs of grains i, j (dof -1: dropped)."""
    gi, gj = dof_of[i], dof_of[j]
    loc = np.column_stack([gi, gi + 1, gi + 2, gj, gj + 1, gj + 2])
    loc[gi < 0, :3] = -1
    loc[gj < 0, 3:] = -1
    blk = weights[:, None, None] * vecs[:, :, None] * vecs[:, None, :]
    rows = np.broadcast_to(loc[:, :, None], blk.shape).ravel()
    cols = np.broadcast_to(loc[:, None, :], blk.shape).ravel()
    ok = (rows >= 0) & (cols >= 0)
    return sp.coo_matrix((blk.ravel()[ok], (rows[ok], cols[ok])), shape=(n, n)).tocsr()


class DynamicalMatrix:
    """Stiffness, masses and dynamical matrices of one Layer dataset (module docstring).

    Attributes: ``grain`` (layer index of each matrix grain), ``dof`` (grain -> first dof or
    -1), ``mass`` (per dof: m, m, m R^2/2), ``K`` (symmetric tangent stiffness per contact
    rule, CSR), ``quasi_sliding`` (contact mask), ``asymmetry``, ``n_rattlers``,
    ``n_floating`` (grains of clusters without a substrate contact), ``kn``.
    """

    def __init__(self, ds: xr.Dataset, *, epsilon=defaults.EPSILON, require_static=True):
        check_layer(ds, require_static=require_static)
        self.epsilon = float(epsilon)
        fixed = ds["fixed"].values.astype(bool)
        ci = ds["contact_i"].values.astype(np.int64)
        cj = ds["contact_j"].values.astype(np.int64)
        live = ~(fixed[ci] & fixed[cj])
        N = fixed.size
        self.kn, self.kt, self.mu = (float(ds.attrs[k]) for k in ("kn", "kt", "mu"))
        has_contact = np.zeros(N, bool)
        has_contact[ci[live]] = True
        has_contact[cj[live]] = True
        mobile = ~fixed & has_contact
        self.n_rattlers = int((~fixed & ~has_contact).sum())
        # clusters of mobile grains that no contact ties to the substrate
        g = sp.coo_matrix((np.ones(live.sum()), (ci[live], cj[live])), shape=(N, N))
        _, lab = connected_components(g, directed=False)
        grounded = np.zeros(lab.max() + 1, bool)
        grounded[lab[fixed]] = True
        floating = mobile & ~grounded[lab]
        self.n_floating = int(floating.sum())
        anchors = np.array([np.flatnonzero(floating & (lab == c))[0]
                            for c in np.unique(lab[floating])], np.int64)
        work = _with_ghost(ds, anchors) if anchors.size else ds
        lr = LinearResponse(work, eps=_NEVER_SLIDING)
        K = lr.K.tocsr()
        self.grain = np.flatnonzero(lr.dof[:N] >= 0)
        self.dof = lr.dof[:N].copy()
        n = lr.ndof
        R = ds["radius"].values.astype(float)
        if anchors.size:       # remove the ghost contacts' springs (fn = ft = 0)
            A = anchors.size
            a_n, a_xi = _a_vectors(np.ones(A), np.zeros(A), np.full(A, R.max()), R[anchors])
            ghost_dof = np.full(N + 1, -1, np.int64)
            ghost_dof[:N] = self.dof
            gi = np.full(A, N)
            K = (K - _outer_sum(ghost_dof, gi, anchors, a_n, np.full(A, self.kn), n)
                 - _outer_sum(ghost_dof, gi, anchors, a_xi, np.full(A, self.kt), n))
        nrm = sp.linalg.norm(K + K.T)
        self.asymmetry = float(sp.linalg.norm(K - K.T) / nrm) if nrm > 0 else 0.0
        K_stick = ((K + K.T) * 0.5).tocsr()
        K_stick.eliminate_zeros()
        fn = ds["fn"].values.astype(float); ft = ds["ft"].values.astype(float)
        with np.errstate(divide="ignore", invalid="ignore"):
            mob = np.where(fn > 0, np.abs(ft) / (self.mu * fn), np.where(ft == 0, 0.0, np.inf))
        self.mobilisation = mob
        self.quasi_sliding = live & (mob >= 1.0 - self.epsilon)
        q = np.flatnonzero(self.quasi_sliding)
        _, a_xi = _a_vectors(ds["nx"].values[q], ds["ny"].values[q], R[ci[q]], R[cj[q]])
        K_slide = (K_stick - _outer_sum(self.dof, ci[q], cj[q], a_xi,
                                        np.full(q.size, self.kt), n)).tocsr()
        self.K = {"sticking": K_stick, "sliding": K_slide}
        m = ds["mass"].values.astype(float)[self.grain]
        self.mass = np.column_stack([m, m, 0.5 * m * R[self.grain] ** 2]).ravel()
        self.ndof = n
        self.live = live
        self.ci, self.cj = ci, cj

    def matrix(self, rule: str) -> sp.csr_matrix:
        """The dynamical matrix ``M^-1/2 K M^-1/2`` (CSR, units g / <d>) of a contact rule."""
        if rule not in self.K:
            raise InputError(f"contact rule {rule!r}; choose one of {list(self.K)}")
        s = sp.diags(1.0 / np.sqrt(self.mass))
        return (s @ self.K[rule] @ s).tocsr()

    def constraints(self, rule: str) -> int:
        """Constraints of the contacts on the matrix grains: 2 per sticking contact (normal
        and tangential), 1 per contact without tangential spring (``sliding`` rule)."""
        on = self.live & ((self.dof[self.ci] >= 0) | (self.dof[self.cj] >= 0))
        n_slide = int((on & self.quasi_sliding).sum()) if rule == "sliding" else 0
        return 2 * int(on.sum()) - n_slide

    def displacements(self, e: np.ndarray) -> np.ndarray:
        """Displacement field ``u = M^-1/2 e`` of mass-weighted vectors e (ndof, ...)."""
        return e / np.sqrt(self.mass).reshape((-1,) + (1,) * (e.ndim - 1))


def _with_ghost(ds: xr.Dataset, anchors: np.ndarray) -> xr.Dataset:
    """``ds`` plus one fixed ghost grain (index N, far below) in contact, without force,
    with each grain of ``anchors`` (normal (1, 0))."""
    N = ds.sizes["grain"]
    A = anchors.size
    g = {v: np.append(ds[v].values, val) for v, val in
         (("x", 0.0), ("y", float(ds["y"].values.min()) - 10.0),
          ("radius", float(ds["radius"].values.max())), ("mass", 1.0), ("fixed", 1))}
    c = {"contact_i": np.append(ds["contact_i"].values, np.full(A, N)),
         "contact_j": np.append(ds["contact_j"].values, anchors),
         "nx": np.append(ds["nx"].values, np.ones(A)), "ny": np.append(ds["ny"].values, np.zeros(A)),
         "fn": np.append(ds["fn"].values, np.zeros(A)), "ft": np.append(ds["ft"].values, np.zeros(A))}
    out = xr.Dataset({k: ("grain", v) for k, v in g.items()} | {k: ("contact", v) for k, v in c.items()})
    out.attrs.update(ds.attrs)
    return out
