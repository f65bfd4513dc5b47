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
Optionally (:meth:`LinearResponse.solve_coulomb`, ``slip_iterations > 0``) an active-set
iteration re-classifies the contacts (open / sliding / sticking) from the solution and
re-solves; that response is no longer linear in F0. The path-following alternative, which
changes one contact's state at a time as the load grows, is :mod:`.incremental`
(``point_loads(..., incremental=True)``; with ``near_gap > 0`` the pairs of grains apart by
less than that are added as open contacts, index ``>= n_static``, which it may close).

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
U_MAX = 0.05          # <d>: a Coulomb re-solve moving a grain further is refused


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

    def __init__(self, ds, *, eps=QUASI_SLIDING_EPS, reg=REGULARISATION, refine=REFINE_STEPS,
                 near_gap=0.0):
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
        self.n_static = self.ci.size
        keep = load_path_grains(self.fixed, self.ci, self.cj)
        self.overlap0 = np.zeros(self.n_static)
        if near_gap > 0:
            self._add_near_pairs(float(near_gap), keep)
        lx = self.x[self.cj] - self.x[self.ci]
        lx -= self.L * np.rint(lx / self.L)
        self.ell = np.hypot(lx, self.y[self.cj] - self.y[self.ci])
        with np.errstate(divide="ignore", invalid="ignore"):
            mob = np.where(self.fn > 0, np.abs(self.ft) / (self.mu * self.fn),
                           np.where(self.ft == 0, 0.0, np.inf))
        self.mobilisation = mob
        self.sliding = mob >= 1.0 - self.eps
        self.sign = np.sign(self.ft)
        self.n_removed = int((~self.fixed & ~keep).sum())
        self.dof = np.full(N, -1, np.int64)
        self.dof[keep] = 3 * np.arange(keep.sum())
        self.ndof = 3 * int(keep.sum())
        self._assemble()

    def _add_near_pairs(self, near_gap, keep):
        """Append, as open contacts (no force, ``overlap0 = -gap``), the pairs of grains
        not in contact whose surfaces are less than ``near_gap`` <d> apart (periodic along
        x), between grains of the load path or the substrate, not both fixed."""
        from scipy.spatial import cKDTree
        x = np.mod(self.x, self.L); y = self.y - self.y.min()
        box = [self.L, 4.0 * (y.max() + 1.0)]
        tree = cKDTree(np.column_stack([x, y]), boxsize=box)
        pairs = tree.query_pairs(2.0 * self.R.max() + near_gap, output_type="ndarray")
        if pairs.size == 0:
            return
        i, j = pairs[:, 0].astype(np.int64), pairs[:, 1].astype(np.int64)
        lx = self.x[j] - self.x[i]; lx -= self.L * np.rint(lx / self.L)
        ly = self.y[j] - self.y[i]
        d = np.hypot(lx, ly)
        gap = d - self.R[i] - self.R[j]
        ok_g = keep | self.fixed
        ok = ((gap > 0) & (gap < near_gap) & ok_g[i] & ok_g[j] & ~(self.fixed[i] & self.fixed[j]))
        n = self.x.size
        have = set((np.minimum(self.ci, self.cj) * n + np.maximum(self.ci, self.cj)).tolist())
        key = np.minimum(i, j) * n + np.maximum(i, j)
        ok &= ~np.isin(key, np.fromiter(have, np.int64, len(have)))
        i, j, lx, ly, d, gap = i[ok], j[ok], lx[ok], ly[ok], d[ok], gap[ok]
        order = np.lexsort((j, i))
        i, j, lx, ly, d, gap = (a[order] for a in (i, j, lx, ly, d, gap))
        self.ci = np.concatenate([self.ci, i]); self.cj = np.concatenate([self.cj, j])
        self.nx = np.concatenate([self.nx, lx / d]); self.ny = np.concatenate([self.ny, ly / d])
        z = np.zeros(i.size)
        self.fn = np.concatenate([self.fn, z]); self.ft = np.concatenate([self.ft, z])
        self.overlap0 = np.concatenate([self.overlap0, -gap])

    # ---------------------------------------------------------------- assembly
    def _assemble(self):
        a_n, a_t, a_xi = _local_vectors(self.nx, self.ny, self.R[self.ci], self.R[self.cj])
        self._a = (a_n, a_t, a_xi)
        gi = self.dof[self.ci]; gj = self.dof[self.cj]
        loc = np.column_stack([gi, gi + 1, gi + 2, gj, gj + 1, gj + 2])
        loc[gi < 0, :3] = -1
        loc[gj < 0, 3:] = -1
        self._loc = loc
        keep = self.dof >= 0
        d = np.empty(self.ndof)
        d[0::3] = self.kn; d[1::3] = self.kn; d[2::3] = self.kn * self.R[keep] ** 2
        self.D = d
        self.state0 = ContactState.initial(self)
        self.K = self.stiffness(self.state0)
        self.lu = self.factorize(self.K)

    def local_stiffness(self, idx, active, sliding, sign):
        """6x6 stiffness blocks (len(idx), 6, 6) of contacts ``idx`` in the given states
        (module docstring; zero for an open contact), over ``(u_i, phi_i, u_j, phi_j)``."""
        a_n, a_t, a_xi = self._a
        an, at, ax = a_n[idx], a_t[idx], a_xi[idx]
        ell = self.ell[idx, None, None]
        Kl = (self.kn * an[:, :, None] * an[:, None, :]
              - (self.fn[idx, None, None] / ell) * at[:, :, None] * at[:, None, :]
              + (self.ft[idx, None, None] / ell) * an[:, :, None] * at[:, None, :])
        sl = sliding[idx]
        st = ~sl
        Kl[st] += self.kt * ax[st, :, None] * ax[st, None, :]
        Kl[sl] += ((sign[idx][sl] * self.mu * self.kn)[:, None, None]
                   * ax[sl, :, None] * an[sl, None, :])
        Kl[~active[idx]] = 0.0
        return Kl

    def stiffness(self, state: "ContactState"):
        """Sparse K (CSC, reduced dofs) for a contact state (module docstring)."""
        on = np.flatnonzero(state.active)
        Kl = self.local_stiffness(on, state.active, state.sliding, state.sign)
        loc = self._loc[on]
        rows = np.broadcast_to(loc[:, :, None], Kl.shape).ravel()
        cols = np.broadcast_to(loc[:, None, :], Kl.shape).ravel()
        ok = (rows >= 0) & (cols >= 0)
        return sp.coo_matrix((Kl.ravel()[ok], (rows[ok], cols[ok])),
                             shape=(self.ndof, self.ndof)).tocsc()

    def factorize(self, K):
        return spla.splu((K + sp.diags(self.reg * self.D)).tocsc())

    def constant_forces(self, state: "ContactState") -> np.ndarray:
        """Generalised forces (ndof,) of the state's constant force changes (opened
        contacts release their force; newly sliding ones drop onto the cone)."""
        a_n, _, a_xi = self._a
        q = a_n * state.dfn_c[:, None] + a_xi * state.dft_c[:, None]
        out = np.zeros(self.ndof)
        ok = self._loc >= 0
        np.add.at(out, self._loc[ok], q[ok])
        return out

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

    def contact_changes(self, u, state: "ContactState | None" = None) -> dict:
        """Per-contact changes for displacements ``u`` (ndof,) or (ndof, k):

        ``dfn, dft``: the change of the force vector of i on j projected on the static
        frame (n, t) -- what the coarse graining of a response takes; ``dfn_spring,
        dft_spring``: the changes of the normal and tangential force magnitudes carried by
        the rotating contact frame (for opening / slip counts). Shapes (C,) or (k, C).
        ``state``: the contact state u was solved with (default: the initial one).
        """
        st = self.state0 if state is None else state
        u = np.asarray(u, float)
        one = u.ndim == 1
        U = (u[:, None] if one else u).T          # (k, ndof)
        un, ut, uxi = self._relative(U)
        dfn_s = np.where(st.active, -self.kn * un + st.dfn_c, st.dfn_c)
        dft_s = np.where(st.sliding, st.sign * self.mu * (-self.kn * un) + st.dft_c,
                         np.where(st.active, -self.kt * uxi, 0.0) + st.dft_c)
        dbeta = np.where(st.active, ut / self.ell, 0.0)
        out = {"dfn": dfn_s - self.ft * dbeta, "dft": dft_s + self.fn * dbeta,
               "dfn_spring": dfn_s, "dft_spring": dft_s}
        return {k: v[0] for k, v in out.items()} if one else out

    def _relative(self, U):
        """(a_n.q, a_t.q, a_xi.q) per contact for displacement rows U (k, ndof)."""
        q = np.where(self._loc[None] >= 0, U[:, np.maximum(self._loc, 0)], 0.0)  # (k, C, 6)
        a_n, a_t, a_xi = self._a
        return (np.einsum("kcs,cs->kc", q, a_n), np.einsum("kcs,cs->kc", q, a_t),
                np.einsum("kcs,cs->kc", q, a_xi))

    def violations(self, ch) -> tuple:
        """(would open, would slip) counts of contacts for changes ``ch`` (last axis C)."""
        fn1 = self.fn + ch["dfn_spring"]
        ft1 = self.ft + ch["dft_spring"]
        opened = (fn1 < 0).sum(axis=-1)
        slip = ((~self.sliding) & (fn1 >= 0) & (np.abs(ft1) > self.mu * fn1 * (1 + 1e-12))).sum(axis=-1)
        return opened, slip

    def point_loads(self, grains, thetas, F0, *, slip_iterations=0, incremental=False):
        """Response to ``F0 (sin theta, -cos theta)`` on each grain, each theta (degrees).

        ``slip_iterations = 0``: the linear response (one LU for all). ``> 0``: the
        Coulomb-corrected response of :meth:`solve_coulomb` for each (grain, theta), with
        at most that many re-solves; no longer linear in F0.
        Returns (changes dict with arrays (n_grains, n_theta, C), residual (n_grains, n_theta),
        info dict of (n_grains, n_theta) arrays: ``iterations``, ``status`` (0 converged,
        1 out of iterations, 2 stopped at a mechanism),
        ``n_opened``, ``n_slid``, ``n_sliding``).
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
        C = self.ci.size
        n0 = int(self.state0.sliding.sum())
        if incremental:
            from .incremental import BaseSolver, initial_state, path_response
            ch = {k: np.empty((G * T, C)) for k in ("dfn", "dft", "dfn_spring", "dft_spring")}
            res = np.zeros(G * T)
            keys = ("status", "events", "n_slid", "n_opened", "n_closed", "n_sliding_end",
                    "unresolved")
            info = {k: np.empty(G * T, np.int64) for k in keys}
            info["lam"] = np.empty(G * T); info["u_max"] = np.empty(G * T)
            solver = BaseSolver(self, *initial_state(self))
            for k in range(G * T):
                c1, i1 = path_response(self, F[:, k], solver=solver)
                for key in ch:
                    ch[key][k] = c1[key]
                for key in info:
                    info[key][k] = i1[key]
        elif slip_iterations <= 0:
            u, res = self.solve(F)
            ch = self.contact_changes(u)
            info = {"iterations": np.zeros(G * T, np.int64), "status": np.zeros(G * T, np.int64),
                    "n_opened": np.zeros(G * T, np.int64), "n_slid": np.zeros(G * T, np.int64),
                    "n_sliding": np.full(G * T, n0)}
        else:
            ch = {k: np.empty((G * T, C)) for k in ("dfn", "dft", "dfn_spring", "dft_spring")}
            res = np.empty(G * T)
            info = {k: np.empty(G * T, np.int64)
                    for k in ("iterations", "status", "n_opened", "n_slid", "n_sliding")}
            for k in range(G * T):
                c1, r1, st, it, ok = self.solve_coulomb(F[:, k], slip_iterations)
                for key in ch:
                    ch[key][k] = c1[key]
                res[k] = r1
                info["iterations"][k] = it; info["status"][k] = ok
                info["n_opened"][k] = int((~st.active).sum())
                info["n_slid"][k] = int((st.sliding & ~self.state0.sliding).sum())
                info["n_sliding"][k] = int(st.sliding.sum())
        return ({k: v.reshape(G, T, C) for k, v in ch.items()}, res.reshape(G, T),
                {k: v.reshape(G, T) for k, v in info.items()})

    def solve_coulomb(self, F, max_iter):
        """Active-set Coulomb correction of the response to one right-hand side F.

        Start from the linear solution; then repeatedly classify every contact from its
        elastic trial forces ``fn* = fn - kn a_n.q``, ``ft* = ft - kt a_xi.q``: open if
        ``fn* <= 0`` (its force is released), sliding with ``sign(ft*)`` if ``|ft*| > mu fn*``
        (the tangential force is put on the cone, ``ft + dft = sign mu (fn + dfn)``), sticking
        otherwise; re-assemble, re-factorize and re-solve, until the classification
        reproduces itself (status 0), or ``max_iter`` re-solves were done (status 1). If a
        re-solve moves a grain by more than ``U_MAX`` (the new contact state is a mechanism,
        or nearly: the small-displacement picture no longer holds, the layer rearranges),
        the previous state's solution is kept (status 2).
        Returns (changes, residual, state, iterations, status).
        """
        st = self.state0
        K, lu = self.K, self.lu
        u, res = self._solve_with(K, lu, F + self.constant_forces(st))
        for it in range(1, max_iter + 1):
            new = ContactState.from_trial(self, u)
            if new.same_as(st) and it > 1:
                return self.contact_changes(u, st), res, st, it - 1, 0
            K1 = self.stiffness(new)
            u1, res1 = self._solve_with(K1, self.factorize(K1), F + self.constant_forces(new))
            if np.abs(u1.reshape(-1, 3)[:, :2]).max() > U_MAX:
                return self.contact_changes(u, st), res, st, it - 1, 2
            st, u, res = new, u1, res1
        status = 0 if ContactState.from_trial(self, u).same_as(st) else 1
        return self.contact_changes(u, st), res, st, max_iter, status

    def _solve_with(self, K, lu, F):
        u = lu.solve(F)
        for _ in range(self.refine):
            u = u + lu.solve(F - K @ u)
        return u, float(np.linalg.norm(K @ u - F) / max(np.linalg.norm(F), 1e-300))


class ContactState:
    """Which contacts are active (closed), which slide and in which sense, and the constant
    parts ``dfn_c``, ``dft_c`` of their force changes."""

    def __init__(self, active, sliding, sign, dfn_c, dft_c):
        self.active, self.sliding, self.sign = active, sliding, sign
        self.dfn_c, self.dft_c = dfn_c, dft_c

    @classmethod
    def initial(cls, lr: "LinearResponse") -> "ContactState":
        """All contacts closed; quasi-sliding ones (mobilisation >= 1 - eps) on the cone,
        following fn (``dft = sign(ft) mu dfn``, no constant part)."""
        C = lr.ci.size
        active = np.arange(C) < lr.n_static
        return cls(active, lr.sliding & active, np.where(active, lr.sign, 0.0), np.zeros(C),
                   np.zeros(C))

    @classmethod
    def from_trial(cls, lr: "LinearResponse", u) -> "ContactState":
        un, _, uxi = (v[0] for v in lr._relative(np.asarray(u, float)[None, :]))
        fn_t = lr.fn - lr.kn * un
        ft_t = lr.ft - lr.kt * uxi
        active = fn_t > 0
        sliding = active & (np.abs(ft_t) > lr.mu * fn_t)
        sign = np.where(sliding, np.sign(ft_t), 0.0)
        dfn_c = np.where(active, 0.0, -lr.fn)
        dft_c = np.where(active, np.where(sliding, sign * lr.mu * lr.fn - lr.ft, 0.0), -lr.ft)
        return cls(active, sliding, sign, dfn_c, dft_c)

    def same_as(self, other) -> bool:
        return (np.array_equal(self.active, other.active)
                and np.array_equal(self.sliding, other.sliding)
                and np.array_equal(self.sign[self.sliding], other.sign[other.sliding]))
