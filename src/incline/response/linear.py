"""Linear response of a static packing to forces on its grains: one sparse LU per layer.

Contact model (the DEM's, ``incline.dem``), for a pair i < j with branch ``l = r_j - r_i``,
``n = l/|l|``, ``t = (-n_y, n_x)``: force on j ``fn n + ft t``, on i the opposite, torque
``-R ft`` on both, ``fn = kn delta``, ``ft = -kt xi`` capped at ``mu fn``. Degrees of freedom:
``(u_x, u_y, phi)`` of every mobile grain; substrate grains do not move.

Linearisation about the static state (existing ``fn``, ``ft`` taken from the dataset, ``|l|``
from the positions), with ``du = u_j - u_i`` and the 6-vectors over ``(u_i, phi_i, u_j, phi_j)``
``a_n = (-n, 0, n, 0)``, ``a_t = (-t, 0, t, 0)``, ``a_xi = (-t, -R_i, t, -R_j)``:

    d delta = -a_n.q,   d xi = a_xi.q,   d beta = a_t.q / |l|   (rotation of the contact frame)
    dfn = -kn a_n.q,    dft = -kt a_xi.q  (sticking)
    change of the force vector on j:  dF = (dfn - ft dbeta) n + (dft + fn dbeta) t

and the contact's stiffness ``K = kn a_n a_n^T + kt a_xi a_xi^T - (fn/|l|) a_t a_t^T
+ (ft/|l|) a_n a_t^T`` (the last two: the existing forces turning with the frame; the
``ft`` term makes K non-symmetric). ``K u = F`` for external forces F.

Sliding contacts: a contact whose mobilisation ``|ft| / (mu fn) >= 1 - eps`` (``eps =
incline.config.QUASI_SLIDING_EPS``) is treated as sliding for the whole response: its
tangential spring is removed and its tangential force follows the normal force on the
Coulomb cone, ``dft = s mu dfn`` with ``s = sign(ft)`` (contribution ``s mu kn a_xi a_n^T``).
This is the loading branch of the Coulomb law: a quasi-sliding contact has almost no
elastic reserve, and a load that moves it further along the cone makes it slide; a load
that would unload it elastically is mis-treated (the response is only piecewise linear
there). Contacts are never opened or closed by the linear response; how many would open
(``fn + dfn < 0``) or slip (``|ft + dft| > mu (fn + dfn)``) for the applied force is counted.

Floppy modes: mobile grains without a contact path to the substrate (including grains with
no contact) are removed (they carry nothing of a load applied elsewhere). What is left may
still have zero modes (a grain whose contacts all slide spins freely; a disc on a single
contact rolls). The LU is therefore computed for ``K + reg * D`` with ``D = kn`` on
translations and ``kn R^2`` on rotations and ``reg = 1e-9`` by default, followed by
``refine`` steps of iterative refinement against the unregularised K; the relative residual
``|K u - F| / |F|`` is reported per right-hand side. A load that excites a mechanism shows
a residual of order 1 rather than ~1e-12.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..config import QUASI_SLIDING_EPS
from .loads import load_path_grains

REGULARISATION = 1e-9
REFINE_STEPS = 2


def _local_vectors(nx, ny, Ri, Rj):
    """a_n, a_t, a_xi of every contact, shape (C, 6)."""
    C = nx.size
    tx, ty = -ny, nx
    z = np.zeros(C)
    a_n = np.column_stack([-nx, -ny, z, nx, ny, z])
    a_t = np.column_stack([-tx, -ty, z, tx, ty, z])
    a_xi = np.column_stack([-tx, -ty, -Ri, tx, ty, -Rj])
    return a_n, a_t, a_xi


class LinearResponse:
    """Stiffness matrix of a static Layer dataset, factorized once.

    Attributes: ``K`` (unregularised, CSC, reduced dofs), ``dof`` (grain -> first dof or -1),
    ``sliding`` (contact mask), ``n_removed`` (mobile grains without load path), ``reg``.
    """

    def __init__(self, ds, *, eps=QUASI_SLIDING_EPS, reg=REGULARISATION, refine=REFINE_STEPS):
        self.x = ds["x"].values.astype(float)
        self.y = ds["y"].values.astype(float)
        self.R = ds["radius"].values.astype(float)
        self.fixed = ds["fixed"].values.astype(bool)
        self.ci = ds["contact_i"].values.astype(np.int64)
        self.cj = ds["contact_j"].values.astype(np.int64)
        self.nx = ds["nx"].values.astype(float)
        self.ny = ds["ny"].values.astype(float)
        self.fn = ds["fn"].values.astype(float)
        self.ft = ds["ft"].values.astype(float)
        self.kn = float(ds.attrs["kn"]); self.kt = float(ds.attrs["kt"])
        self.mu = float(ds.attrs["mu"]); self.L = float(ds.attrs["L"])
        self.reg = float(reg); self.refine = int(refine); self.eps = float(eps)
        N = self.x.size
        lx = self.x[self.cj] - self.x[self.ci]
        lx -= self.L * np.rint(lx / self.L)
        self.ell = np.hypot(lx, self.y[self.cj] - self.y[self.ci])
        with np.errstate(divide="ignore", invalid="ignore"):
            mob = np.where(self.fn > 0, np.abs(self.ft) / (self.mu * self.fn),
                           np.where(self.ft == 0, 0.0, np.inf))
        self.mobilisation = mob
        self.sliding = mob >= 1.0 - self.eps
        self.sign = np.sign(self.ft)
        keep = load_path_grains(self.fixed, self.ci, self.cj)
        self.n_removed = int((~self.fixed & ~keep).sum())
        self.dof = np.full(N, -1, np.int64)
        self.dof[keep] = 3 * np.arange(keep.sum())
        self.ndof = 3 * int(keep.sum())
        self._assemble()

    # ---------------------------------------------------------------- assembly
    def _assemble(self):
        a_n, a_t, a_xi = _local_vectors(self.nx, self.ny, self.R[self.ci], self.R[self.cj])
        self._a = (a_n, a_t, a_xi)
        ell = self.ell[:, None, None]
        Kl = (self.kn * a_n[:, :, None] * a_n[:, None, :]
              - (self.fn[:, None, None] / ell) * a_t[:, :, None] * a_t[:, None, :]
              + (self.ft[:, None, None] / ell) * a_n[:, :, None] * a_t[:, None, :])
        st = ~self.sliding
        Kl[st] += self.kt * a_xi[st, :, None] * a_xi[st, None, :]
        sl = self.sliding
        Kl[sl] += ((self.sign[sl] * self.mu * self.kn)[:, None, None]
                   * a_xi[sl, :, None] * a_n[sl, None, :])
        gi = self.dof[self.ci]; gj = self.dof[self.cj]
        loc = np.column_stack([gi, gi + 1, gi + 2, gj, gj + 1, gj + 2])
        loc[gi < 0, :3] = -1
        loc[gj < 0, 3:] = -1
        self._loc = loc
        rows = np.broadcast_to(loc[:, :, None], Kl.shape).ravel()
        cols = np.broadcast_to(loc[:, None, :], Kl.shape).ravel()
        ok = (rows >= 0) & (cols >= 0)
        self.K = sp.coo_matrix((Kl.ravel()[ok], (rows[ok], cols[ok])),
                               shape=(self.ndof, self.ndof)).tocsc()
        keep = self.dof >= 0
        d = np.empty(self.ndof)
        d[0::3] = self.kn; d[1::3] = self.kn; d[2::3] = self.kn * self.R[keep] ** 2
        self.D = d
        self.lu = spla.splu((self.K + sp.diags(self.reg * d)).tocsc())

    # ---------------------------------------------------------------- solving
    def external_vector(self, grains, fx, fy, torque=None) -> np.ndarray:
        """Right-hand side(s) for forces ``(fx, fy)`` (and torques) on ``grains``.
        ``fx, fy`` of shape (k, len(grains)) give k right-hand sides, shape (ndof, k)."""
        grains = np.atleast_1d(np.asarray(grains, np.int64))
        fx = np.atleast_2d(np.asarray(fx, float)); fy = np.atleast_2d(np.asarray(fy, float))
        d = self.dof[grains]
        if (d < 0).any():
            bad = grains[d < 0]
            raise ValueError(f"grains {bad.tolist()} are fixed or have no contact path to the "
                             "substrate: a force on them cannot be carried")
        F = np.zeros((self.ndof, fx.shape[0]))
        for k in range(fx.shape[0]):
            np.add.at(F[:, k], d, fx[k]); np.add.at(F[:, k], d + 1, fy[k])
            if torque is not None:
                np.add.at(F[:, k], d + 2, np.atleast_2d(torque)[k])
        return F

    def solve(self, F):
        """Displacements ``u`` (ndof, k) with ``K u = F``, and the relative residuals (k,)."""
        F = np.asarray(F, float)
        one = F.ndim == 1
        F2 = F[:, None] if one else F
        u = self.lu.solve(F2)
        for _ in range(self.refine):
            u = u + self.lu.solve(F2 - self.K @ u)
        res = np.linalg.norm(self.K @ u - F2, axis=0) / np.maximum(np.linalg.norm(F2, axis=0), 1e-300)
        return (u[:, 0], res[0]) if one else (u, res)

    def contact_changes(self, u) -> dict:
        """Per-contact changes for displacements ``u`` (ndof,) or (ndof, k):

        ``dfn, dft``: the change of the force vector of i on j projected on the static
        frame (n, t) -- what the coarse graining of a response takes; ``dfn_spring,
        dft_spring``: the changes of the normal and tangential force magnitudes carried by
        the rotating contact frame (for opening / slip counts). Shapes (C,) or (k, C).
        """
        u = np.asarray(u, float)
        one = u.ndim == 1
        U = (u[:, None] if one else u).T          # (k, ndof)
        q = np.where(self._loc[None] >= 0, U[:, np.maximum(self._loc, 0)], 0.0)  # (k, C, 6)
        a_n, a_t, a_xi = self._a
        un = np.einsum("kcs,cs->kc", q, a_n)
        ut = np.einsum("kcs,cs->kc", q, a_t)
        uxi = np.einsum("kcs,cs->kc", q, a_xi)
        dfn_s = -self.kn * un
        dft_s = np.where(self.sliding, self.sign * self.mu * dfn_s, -self.kt * uxi)
        dbeta = ut / self.ell
        out = {"dfn": dfn_s - self.ft * dbeta, "dft": dft_s + self.fn * dbeta,
               "dfn_spring": dfn_s, "dft_spring": dft_s}
        return {k: v[0] for k, v in out.items()} if one else out

    def violations(self, ch) -> tuple:
        """(would open, would slip) counts of contacts for changes ``ch`` (last axis C)."""
        fn1 = self.fn + ch["dfn_spring"]
        ft1 = self.ft + ch["dft_spring"]
        opened = (fn1 < 0).sum(axis=-1)
        slip = ((~self.sliding) & (fn1 >= 0) & (np.abs(ft1) > self.mu * fn1 * (1 + 1e-12))).sum(axis=-1)
        return opened, slip

    def point_loads(self, grains, thetas, F0):
        """Response to ``F0 (sin theta, -cos theta)`` on each grain, each theta (degrees).

        Returns (changes dict with arrays (n_grains, n_theta, C), residual (n_grains, n_theta)).
        """
        grains = np.asarray(grains, np.int64)
        th = np.deg2rad(np.asarray(thetas, float))
        G, T = grains.size, th.size
        F = np.zeros((self.ndof, G * T))
        d = self.dof[grains]
        if (d < 0).any():
            raise ValueError(f"load grains {grains[d < 0].tolist()} are fixed or have no "
                             "contact path to the substrate")
        for g in range(G):
            F[d[g], g * T:(g + 1) * T] = F0 * np.sin(th)
            F[d[g] + 1, g * T:(g + 1) * T] = -F0 * np.cos(th)
        u, res = self.solve(F)
        ch = self.contact_changes(u)
        C = self.ci.size
        return {k: v.reshape(G, T, C) for k, v in ch.items()}, res.reshape(G, T)
