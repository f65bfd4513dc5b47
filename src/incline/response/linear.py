"""Linear response of a static packing to forces on its grains: one sparse LU per layer,
and the method ``"linear"`` (:class:`LinearSolver`) built on it.

Degrees of freedom: ``(u_x, u_y, phi)`` of every mobile grain; substrate grains do not move.
The contact law and its linearisation about the static state (existing ``fn``, ``ft`` taken
from the dataset, ``|l|`` from the positions) are those of :mod:`incline.contact_law`:
``K u = F`` for external forces F, with K the sum of the contacts' tangent stiffness
blocks (non-symmetric: the existing ``ft`` turning with the contact frame).

Sliding contacts: a contact whose mobilisation ``|ft| / (mu fn) >= 1 - eps`` (``eps =
incline.config.QUASI_SLIDING_EPS``; :func:`incline.contact_law.on_cone`) is treated as
sliding for the whole response: its tangential spring is removed and its tangential force
follows the normal force on the Coulomb cone, ``dft = s mu dfn`` with ``s = sign(ft)``.
This is the loading branch of the Coulomb law: a quasi-sliding contact has almost no
elastic reserve, and a load that moves it further along the cone makes it slide; a load
that would unload it elastically is mis-treated (the response is only piecewise linear
there). Contacts are never opened or closed by the linear response; how many would open
(``fn + dfn < 0``) or slip (``|ft + dft| > mu (fn + dfn)``) for the applied force is counted.
Optionally (:meth:`LinearResponse.solve_coulomb`, ``slip_iterations > 0``) an active-set
iteration re-classifies the contacts (open / sliding / sticking) from the solution and
re-solves; that response is no longer linear in F0. The path-following alternative, which
changes one contact's state at a time as the load grows, is :mod:`.incremental`; with
``near_gap > 0`` the pairs of grains apart by less than that are added here as open
contacts, index ``>= n_static``, which the path may close.

Floppy modes: mobile grains without a contact path to the substrate (including grains with
no contact) are removed (they carry nothing of a load applied elsewhere). What is left may
still have zero modes (a grain whose contacts all slide spins freely; a disc on a single
contact rolls). The LU is therefore computed for ``K + reg * D`` with ``D = kn`` on
translations and ``kn R^2`` on rotations and ``reg = REGULARISATION`` by default, followed
by ``refine`` steps of iterative refinement against the unregularised K; the relative
residual ``|K u - F| / |F|`` is reported per right-hand side: of the order of the
round-off for a load the network carries, of order 1 for one that excites a mechanism.

Rolling resistance (a layer with ``rolling_friction`` > 0): each closed contact adds the
rotational stiffness of its rolling spring between the two grains' rotations, or, at its
rolling limit (``|M| >= mu_r R_eff fn (1 - eps)``, "sliding in rolling", the same eps),
``dM = sign(M) mu_r R_eff dfn`` (:class:`incline.contact_law.Rolling`); the Coulomb
active-set classifies the rolling state from the trial moments as it does the tangential
one. The changes then also hold ``dmr``, the change of each contact's rolling moment.
"""
from __future__ import annotations

import logging

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..config import QUASI_SLIDING_EPS
from ..contact_law import (TRIAL_SLIP_TOL, Rolling, beyond_cone, contact_stiffness,
                           force_vector_change, frame_rotation, kinematic_vectors, mobilisation,
                           on_cone, rolling_moment_rates, rolling_vector, spring_force_rates)
from .coarse import Contacts, force_vectors, tn_components
from .loads import load_path_grains
from .solver import Block, ForceChanges, ResponseOptions

log = logging.getLogger(__name__)

REGULARISATION = 1e-9
REFINE_STEPS = 2
U_MAX = 0.05          # <d>: a Coulomb re-solve moving a grain further is refused

QUASI_SLIDING_WARN = 0.01
"""Fraction of quasi-sliding contacts (mobilisation >= 1 - eps) above which the linear
and incremental methods warn that the linear response departs from the DEM relaxation
(docs/response.md has the layers on which it was measured)."""


class LinearResponse:
    """Stiffness matrix of a static Layer dataset, factorized once (at the first solve).

    Attributes: ``K`` (unregularised, CSC, reduced dofs), ``lu`` (its regularised LU),
    ``dof`` (grain -> first dof or -1), ``sliding`` (contact mask), ``n_removed`` (mobile
    grains without load path), ``reg``.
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
        self.roll = Rolling.of_layer(ds, self.ci, self.cj, self.R)   # None: no rolling resistance
        keep = load_path_grains(self.fixed, self.ci, self.cj)
        self.overlap0 = np.zeros(self.n_static)
        if near_gap > 0:
            self._add_near_pairs(float(near_gap), keep)
        lx = self.x[self.cj] - self.x[self.ci]
        lx -= self.L * np.rint(lx / self.L)
        self.ell = np.hypot(lx, self.y[self.cj] - self.y[self.ci])
        closed = self.fn > 0
        with np.errstate(divide="ignore", invalid="ignore"):
            self.mobilisation = np.where(closed, mobilisation(self.fn, self.ft, self.mu),
                                         np.where(self.ft == 0, 0.0, np.inf))
        # quasi-sliding; a contact without normal force slides if it has a tangential one
        self.sliding = np.where(closed, on_cone(self.fn, self.ft, self.mu, self.eps),
                                self.ft != 0)
        self.sign = np.sign(self.ft)
        C = self.ci.size
        if self.roll is None:
            self.rolling, self.rsign = np.zeros(C, bool), np.zeros(C)
        else:   # at the rolling limit (to eps): "sliding in rolling"
            self.rolling = closed & self.roll.at_limit(self.fn, self.eps)
            self.rsign = np.sign(self.roll.mr)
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
        if self.roll is not None:
            self.roll = self.roll.extend(self.R[i], self.R[j])
        self.overlap0 = np.concatenate([self.overlap0, -gap])

    # ---------------------------------------------------------------- assembly
    def _assemble(self):
        a_n, a_t, a_xi = kinematic_vectors(self.nx, self.ny, self.R[self.ci], self.R[self.cj])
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
        self._lu = None

    @property
    def lu(self):
        """The sparse LU of ``K + reg D`` (the initial state's), made at its first use: the
        incremental method factorizes its own base state instead (:class:`.incremental.BaseSolver`)."""
        if self._lu is None:
            self._lu = self.factorize(self.K)
        return self._lu

    def local_stiffness(self, idx, active, sliding, sign, rolling=None, rsign=None):
        """6x6 stiffness blocks (len(idx), 6, 6) of contacts ``idx`` in the given states
        (:func:`incline.contact_law.contact_stiffness`; zero for an open contact), over
        ``(u_i, phi_i, u_j, phi_j)``; ``rolling``, ``rsign``: the rolling states (with
        rolling resistance; default: none at the limit)."""
        a_n, a_t, a_xi = self._a
        terms = None
        if self.roll is not None:
            rolling = np.zeros(active.size, bool) if rolling is None else rolling
            rsign = np.zeros(active.size) if rsign is None else rsign
            terms = (self.roll.k_roll[idx], self.roll.m_coef[idx], rolling[idx], rsign[idx])
        return contact_stiffness(a_n[idx], a_t[idx], a_xi[idx], self.fn[idx], self.ft[idx],
                                 self.ell[idx], self.kn, self.kt, self.mu, active[idx],
                                 sliding[idx], sign[idx], terms)

    def stiffness(self, state: "ContactState"):
        """Sparse K (CSC, reduced dofs) for a contact state (module docstring)."""
        on = np.flatnonzero(state.active)
        Kl = self.local_stiffness(on, state.active, state.sliding, state.sign, state.rolling,
                                  state.rsign)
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
        if self.roll is not None:
            q = q + rolling_vector(q.shape[0]) * state.dm_c[:, None]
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
        dfn, dft, _ = spring_force_rates(un, uxi, self.kn, self.kt, self.mu, st.active,
                                         st.sliding, st.sign)
        dfn_s = np.where(st.active, dfn + st.dfn_c, st.dfn_c)
        dft_s = dft + st.dft_c
        dfn_v, dft_v = force_vector_change(self.fn, self.ft, dfn_s, dft_s,
                                           frame_rotation(ut, self.ell, st.active))
        out = {"dfn": dfn_v, "dft": dft_v, "dfn_spring": dfn_s, "dft_spring": dft_s}
        if self.roll is not None:
            dm, _ = rolling_moment_rates(self._rotation(U), dfn, self.roll, st.active,
                                         st.rolling, st.rsign)
            out["dmr"] = dm + st.dm_c
        return {k: v[0] for k, v in out.items()} if one else out

    def _rotation(self, U):
        """``a_r.q = phi_j - phi_i`` per contact for displacement rows U (k, ndof)."""
        q = np.where(self._loc[None] >= 0, U[:, np.maximum(self._loc, 0)], 0.0)
        return q[:, :, 5] - q[:, :, 2]

    def change_keys(self):
        """The keys of :meth:`contact_changes`."""
        keys = ("dfn", "dft", "dfn_spring", "dft_spring")
        return keys + (("dmr",) if self.roll is not None else ())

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
        slip = ((~self.sliding) & (fn1 >= 0)
                & beyond_cone(fn1, ft1, self.mu, TRIAL_SLIP_TOL)).sum(axis=-1)
        return opened, slip

    def load_vectors(self, grains, thetas, F0) -> np.ndarray:
        """Right-hand sides (ndof, n_grains * n_theta), load-major, of the forces
        ``F0 (sin theta, -cos theta)`` (<m> g) on each grain, each theta (degrees)."""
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
        return F

    def point_loads(self, grains, thetas, F0, *, slip_iterations=0):
        """Response to ``F0 (sin theta, -cos theta)`` on each grain, each theta (degrees).

        ``slip_iterations = 0``: the linear response (one LU for all). ``> 0``: the
        Coulomb-corrected response of :meth:`solve_coulomb` for each (grain, theta), with
        at most that many re-solves; no longer linear in F0.
        Returns (changes dict with arrays (n_grains, n_theta, C), residual (n_grains, n_theta),
        info dict of (n_grains, n_theta) arrays: ``iterations``, ``status`` (0 converged,
        1 out of iterations, 2 stopped at a mechanism),
        ``n_opened``, ``n_slid``, ``n_sliding``).
        """
        F = self.load_vectors(grains, thetas, F0)
        G, T = np.size(grains), np.size(thetas)
        C = self.ci.size
        n0 = int(self.state0.sliding.sum())
        if slip_iterations <= 0:
            u, res = self.solve(F)
            ch = self.contact_changes(u)
            info = {"iterations": np.zeros(G * T, np.int64), "status": np.zeros(G * T, np.int64),
                    "n_opened": np.zeros(G * T, np.int64), "n_slid": np.zeros(G * T, np.int64),
                    "n_sliding": np.full(G * T, n0)}
        else:
            ch = {k: np.empty((G * T, C)) for k in self.change_keys()}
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
    parts ``dfn_c``, ``dft_c`` of their force changes; with rolling resistance which are at
    the rolling limit (``rolling``, sense ``rsign``) and the constant part ``dm_c`` of their
    moment changes (defaults: none)."""

    def __init__(self, active, sliding, sign, dfn_c, dft_c, rolling=None, rsign=None, dm_c=None):
        self.active, self.sliding, self.sign = active, sliding, sign
        self.dfn_c, self.dft_c = dfn_c, dft_c
        C = active.size
        self.rolling = np.zeros(C, bool) if rolling is None else rolling
        self.rsign = np.zeros(C) if rsign is None else rsign
        self.dm_c = np.zeros(C) if dm_c is None else dm_c

    @classmethod
    def initial(cls, lr: "LinearResponse") -> "ContactState":
        """All contacts closed; quasi-sliding ones (mobilisation >= 1 - eps) on the cone,
        following fn (``dft = sign(ft) mu dfn``, no constant part)."""
        C = lr.ci.size
        active = np.arange(C) < lr.n_static
        return cls(active, lr.sliding & active, np.where(active, lr.sign, 0.0), np.zeros(C),
                   np.zeros(C), lr.rolling & active, np.where(active, lr.rsign, 0.0))

    @classmethod
    def from_trial(cls, lr: "LinearResponse", u) -> "ContactState":
        un, _, uxi = (v[0] for v in lr._relative(np.asarray(u, float)[None, :]))
        fn_t = lr.fn - lr.kn * un
        ft_t = lr.ft - lr.kt * uxi
        active = fn_t > 0
        sliding = active & beyond_cone(fn_t, ft_t, lr.mu)
        sign = np.where(sliding, np.sign(ft_t), 0.0)
        dfn_c = np.where(active, 0.0, -lr.fn)
        dft_c = np.where(active, np.where(sliding, sign * lr.mu * lr.fn - lr.ft, 0.0), -lr.ft)
        if lr.roll is None:
            return cls(active, sliding, sign, dfn_c, dft_c)
        ro = lr.roll
        m_t = ro.mr - ro.k_roll * lr._rotation(np.asarray(u, float)[None, :])[0]
        rolling = active & (np.abs(m_t) > ro.m_coef * fn_t)
        rsign = np.where(rolling, np.sign(m_t), 0.0)
        dm_c = np.where(active, np.where(rolling, rsign * ro.m_coef * lr.fn - ro.mr, 0.0), -ro.mr)
        return cls(active, sliding, sign, dfn_c, dft_c, rolling, rsign, dm_c)

    def same_as(self, other) -> bool:
        return (np.array_equal(self.active, other.active)
                and np.array_equal(self.sliding, other.sliding)
                and np.array_equal(self.sign[self.sliding], other.sign[other.sliding])
                and np.array_equal(self.rolling, other.rolling)
                and np.array_equal(self.rsign[self.rolling], other.rsign[other.rolling]))


class LinearSolver:
    """Method ``"linear"``: the response of the static contact network to an
    infinitesimal load (:class:`LinearResponse`, built once per layer; the force changes
    are linear in F0), or with ``options.slip_iterations > 0`` its Coulomb active-set
    correction (:meth:`LinearResponse.solve_coulomb`, not linear in F0)."""
    name = "linear"
    near_gap = 0.0     # <d>: pairs of grains this close are added as open contacts

    def __init__(self, layer_ds, options: ResponseOptions):
        self.ds = layer_ds
        self.options = options
        self.lr = LinearResponse(layer_ds, eps=options.eps, reg=options.reg,
                                 near_gap=self.near_gap)

    def changes(self, load_grains, thetas, F0):
        """(changes, residual, info) of :meth:`LinearResponse.point_loads`."""
        return self.lr.point_loads(load_grains, thetas, F0,
                                   slip_iterations=self.options.slip_iterations)

    def point_loads(self, load_grains, thetas, F0) -> ForceChanges:
        lr, ds = self.lr, self.ds
        ch, res, it = self.changes(load_grains, thetas, F0)
        d_t, d_n = tn_components(*force_vectors(lr.nx, lr.ny, ch["dfn"], ch["dft"]))
        if lr.ci.size > lr.n_static:      # the near pairs the incremental path may close
            contacts = Contacts.from_arrays(ds["x"].values, ds["y"].values, lr.ci, lr.cj,
                                            float(ds.attrs["L"]), float(ds.attrs["y_surface"]))
        else:
            contacts = Contacts.from_layer(ds)
        info = {"residual": ("relative residual |K u - F| / |F| of the linear solve", "1", res)}
        info.update(self.diagnostics(ch, it))
        blocks = [[Block(slice(None), contacts, d_t[g], d_n[g])] for g in range(d_t.shape[0])]
        return ForceChanges(blocks, info, self.layer_attrs(), forces=self.stored_forces(ch),
                            valid=self.valid(it, F0))

    def diagnostics(self, ch, it) -> dict:
        """Per (load, theta) diagnostics: name -> (long_name, units, array)."""
        info = {"n_sliding": ("contacts treated as sliding (incremental: at the end)", "1",
                              it["n_sliding"])}
        if self.options.slip_iterations > 0:
            info.update({
                "coulomb_iterations": ("re-solves of the Coulomb (active-set) correction", "1", it["iterations"]),
                "coulomb_status": ("0: classification converged; 1: out of iterations; 2: stopped "
                                   "where the next contact state moved grains by more than U_MAX", "1",
                                   it["status"]),
                "n_opened": ("contacts opened by the response", "1", it["n_opened"]),
                "n_slid": ("contacts sticking before that slide in the response", "1", it["n_slid"]),
            })
        else:
            opened, slip = self.lr.violations(ch)
            info.update({
                "n_would_open": ("contacts whose normal force the response would make negative", "1", opened),
                "n_would_slip": ("sticking contacts the response would push beyond Coulomb", "1", slip),
            })
        return info

    def layer_attrs(self) -> dict:
        """Per-layer attributes; warns where many contacts are quasi-sliding."""
        lr, ds = self.lr, self.ds
        eps = self.options.eps
        frac = float(lr.sliding.sum()) / max(1, lr.sliding.size)
        out = {"n_sliding": int(lr.sliding.sum()), "n_removed_grains": lr.n_removed,
               "regularisation": float(self.options.reg), "quasi_sliding_eps": float(eps),
               "coulomb_correction": int(self.options.slip_iterations),
               "quasi_sliding_fraction": frac}
        if lr.roll is not None:
            out["n_rolling_limited"] = int(lr.rolling.sum())
        if frac > QUASI_SLIDING_WARN:
            log.warning(
                "%s layer at alpha %s: %.1f %% of its contacts are within eps = %g of the "
                "Coulomb cone (more than %.0f %%); the linear response departs from the DEM "
                "relaxation on such layers (docs/response.md); method='incremental' follows it",
                ds.attrs.get("prep", "?"), ds.attrs.get("alpha", "?"), 100 * frac, eps,
                100 * QUASI_SLIDING_WARN)
        return out

    def stored_forces(self, ch):
        """The per-contact changes kept with ``store_forces``: ``dfn``, ``dft``."""
        return {"dfn": ch["dfn"], "dft": ch["dft"]}

    def valid(self, it, F0):
        """(G, T) mask of the loads with a response, or None (every load has one)."""
        return None
