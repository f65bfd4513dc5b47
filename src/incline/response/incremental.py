"""Incremental (path-following) Coulomb response: the quasi-static elasto-frictional
response of a static packing to a force that grows from 0 to F0; the method
``"incremental"`` (:class:`IncrementalSolver`).

The linear method (:mod:`.linear`) fixes which contacts slide once and for all: it is the
response to an infinitesimal load. On a layer with many contacts at or near the Coulomb
cone a finite load brings further contacts onto the cone, and makes some of those on it
stick again; the response is then piecewise linear in the load. This module follows that
path exactly, event to event, on the contact network of :class:`.linear.LinearResponse`:

* state per contact: sticking, sliding with sense ``s`` (``ft = s mu fn``), or open
  (``fn = ft = 0``); current spring forces ``fn``, ``ft`` (rotating contact frame);
* in a state, the load rate ``F`` (the full force F0 per unit load parameter ``lam``) gives
  the displacement rate ``u = K(state)^-1 F`` with the tangent stiffness of
  :meth:`.linear.LinearResponse.stiffness`, and the force rates of
  :func:`incline.contact_law.spring_force_rates` (sticking: ``dfn = -kn a_n.u``,
  ``dft = -kt a_xi.u``; sliding: ``dft = s mu dfn``; open: none);
* consistency at the current ``lam`` (no advance), by pivoting one contact at a time, the
  lowest index first (Murty's rule) and re-solving after each change: a sliding contact
  whose elastic trial rate ``-kt a_xi.u`` would take it inside the cone
  (``s dft_trial < mu dfn``) sticks; a sticking contact on the cone (its apex included;
  :func:`incline.contact_law.on_cone` to ``PATH_CONE_TOL``) pushed outwards slides; a
  closed contact at zero normal force unloading opens; an open one at zero overlap
  closing closes (sticking). After ``MAX_PIVOTS`` changes at one load the state is taken
  as it is and counted (``unresolved``). The pivoting may cycle (Murty's rule ends for
  P-matrices only): from ``CYCLE_CHECK_FROM`` pivots on, a state met before at the same
  load (a digest of every array the pivoting changes) repeats with its period, and the
  pivoting jumps by whole periods towards ``MAX_PIVOTS``, to the same state and the same
  bits as pivoting on;
* events: the smallest fraction of the remaining load at which a sticking contact
  reaches the cone (it slides from there, with the sense it reached), a contact's normal
  force reaches zero (it opens), or an open contact's overlap returns to zero (it closes);
  the state advances to it (forces updated linearly) and that contact changes state;
* ends at ``lam = 1`` (status 0); or with status 2 where no quasi-static branch goes on
  (the layer would rearrange; the response up to there is returned): a state is a
  mechanism (its displacement rate would move a grain by more than ``U_MAX`` <d> over the
  rest of the load, or its relative residual is above ``MAX_RESIDUAL``), or
  ``STALL_EVENTS`` events in a row do not advance the load; or after ``max_events``
  events (status 1).

Pairs of grains not in contact whose surfaces are less than ``NEAR_GAP`` = ``U_MAX`` <d>
apart (the small-displacement range) are added as open contacts
(:class:`.linear.LinearResponse` with ``near_gap``), so that the path closes them where the
load brings two grains together. The geometric terms of the stiffness keep the static
forces (they are of order ``fn / (kn <d>)`` of the springs). One sparse LU per layer; each
state change is a low-rank (Woodbury) update of it (:class:`BaseSolver`).

The contacts taken to be on the cone at the start are those with mobilisation at least
``1 - slide_tol`` (default ``LAYER_SLIDING_TOL`` of :mod:`incline.contact_law`: the DEM's
Coulomb cap to its round-off), not the linear method's quasi-sliding ``eps``: a contact
below the cone has an elastic reserve, which this method spends before it slides.

Rolling resistance (a layer with ``rolling_friction`` > 0): each closed contact also has a
rolling state, rolling-sticking (``dM = -k_roll (dphi_j - dphi_i)``) or at its rolling limit
with sense ``s_r`` (``M = s_r mu_r R_eff fn``), handled as the tangential one: the pivoting
sticks a limit contact whose trial rate goes inside (kind 5) and puts on the limit a
sticking one at it pushed outwards (kind 6); a sticking contact reaching its limit is an
event; opening or closing sets M = 0. The limit at the start: ``|M| >= mu_r R_eff fn (1 -
slide_tol)``. ``n_rolled``: contacts rolling-sticking at the start that reached the limit.
"""
from __future__ import annotations

import hashlib
import logging

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..contact_law import (LAYER_SLIDING_TOL, PATH_CONE_TOL, frame_rotation, on_cone,
                           rolling_moment_rates, spring_force_rates)
from .linear import U_MAX, ContactState, LinearResponse, LinearSolver

log = logging.getLogger(__name__)

MAX_PIVOTS = 200      # state changes at one load before the state is taken as it is
CYCLE_CHECK_FROM = 2   # pivots at one load after which a repeated state is looked for
MAX_RESIDUAL = 1e-6
MAX_EVENTS = 2000
STALL_EVENTS = 200    # events in a row without the load advancing: no quasi-static branch
CACHE_BYTES = 2e8     # columns of the base inverse kept per layer
REFINE_TOL = 1e-10    # relative residual below which a solve is not refined further
NEAR_GAP = U_MAX      # <d>: pairs this close may close on the path (the small-displacement range)
#: SuperLU options of the base LU: the stiffness is structurally symmetric (each contact's
#: block couples its two grains both ways) and its diagonal is large in its column, so a
#: minimum-degree ordering of A^T + A with diagonal pivots (kept while at least 0.1 of the
#: column's largest) has half the fill of the default COLAMD one (nnz(L + U) 0.61 M against
#: 1.42 M at N = 3600) and its solves cost about half as much; the solution differs at the
#: round-off (relative 1e-14; docs/response.md, "Cost at the paper scale").
BASE_LU_OPTIONS = {"permc_spec": "MMD_AT_PLUS_A", "diag_pivot_thresh": 0.1,
                   "options": {"SymmetricMode": True}}


def _rates(lr: LinearResponse, u, active, sliding, sign):
    """Per-contact rates for a displacement rate u (ndof,): normal and tangential spring
    force rates, the elastic trial tangential rate, the overlap rate, the frame rotation."""
    un, ut, uxi = (v[0] for v in lr._relative(u[None, :]))
    dfn, dft, dft_trial = spring_force_rates(un, uxi, lr.kn, lr.kt, lr.mu, active, sliding, sign)
    return dfn, dft, dft_trial, -un, frame_rotation(ut, lr.ell, active)


def _first_violation(fn, ft, mu, dfn, dft, dft_trial, ddelta, active, sliding, sign, gap):
    """(index, kind) of the first contact (lowest index: Murty's rule, which ends for
    P-matrix complementarity problems) whose state is inconsistent with the rates at the
    current load, or (-1, 0): 1 a sliding contact whose elastic trial rate goes inside the
    cone, 2 a sticking contact on the cone pushed outwards, 3 a closed contact at zero
    normal force unloading, 4 an open one at zero gap closing."""
    # on the cone, its apex included (a contact just closed: fn = ft = 0)
    at_cone = active & ~sliding & on_cone(fn, ft, mu, PATH_CONE_TOL) & (fn >= 0)
    s = np.where(ft != 0, np.sign(ft), np.sign(dft))
    checks = (active & sliding & (fn > 0) & (sign * dft_trial < mu * dfn),   # 1: sticks
              at_cone & (s * dft > mu * dfn),                                # 2: slides
              active & (fn <= 0) & (dfn < 0),                                # 3: opens
              ~active & (gap >= 0) & (ddelta > 0))                           # 4: closes
    first, why = -1, 0
    for k, bad in enumerate(checks, start=1):
        idx = np.flatnonzero(bad)
        if idx.size and (first < 0 or idx[0] < first):
            first, why = int(idx[0]), k
    return first, why


def _first_event(fn, ft, mu, dfn, dft, active, sliding, gap, ddelta):
    """Fraction x > 0 of the step to each contact's next event (inf: none), and its kind
    (1: reaches the cone, 2: opens, 3: closes)."""
    C = fn.size
    x = np.full(C, np.inf)
    kind = np.zeros(C, np.int64)
    with np.errstate(divide="ignore", invalid="ignore"):
        stick = active & ~sliding
        g = mu * fn
        a_up = dft - mu * dfn           # ft - mu fn grows at this rate
        x_up = np.where(stick & (a_up > 0), (g - ft) / a_up, np.inf)
        a_dn = -dft - mu * dfn          # -ft - mu fn grows at this rate
        x_dn = np.where(stick & (a_dn > 0), (g + ft) / a_dn, np.inf)
        # contacts already on the cone are the pivoting's (_first_violation), not events
        inside = ~on_cone(fn, ft, mu, PATH_CONE_TOL)
        x_cone = np.where(inside, np.maximum(np.minimum(x_up, x_dn), 0.0), np.inf)
        x_open = np.where(active & (fn > 0) & (dfn < 0), -fn / dfn, np.inf)
        x_close = np.where(~active & (ddelta > 0), np.maximum(-gap / ddelta, 0.0), np.inf)
    for k, xx in ((1, x_cone), (2, x_open), (3, x_close)):
        better = xx < x
        x[better] = xx[better]
        kind[better] = k
    return x, kind


def _first_rolling_violation(fn, m, lim, dfn, dm, dm_trial, active, rolling, rsign):
    """(index, kind) of the first contact whose rolling state is inconsistent with the
    rates, or (-1, 0): 5 a contact at its rolling limit whose trial rate goes inside, 6 a
    rolling-sticking contact at its limit pushed outwards (``lim``: mu_r R_eff per fn)."""
    at = active & ~rolling & (np.abs(m) >= lim * fn * (1.0 - PATH_CONE_TOL)) & (fn >= 0)
    s = np.where(m != 0, np.sign(m), np.sign(dm))
    for k, bad in ((5, active & rolling & (fn > 0) & (rsign * dm_trial < lim * dfn)),
                   (6, at & (s * dm > lim * dfn))):
        idx = np.flatnonzero(bad)
        if idx.size:
            yield int(idx[0]), k


def _rolling_event(fn, m, lim, dfn, dm, active, rolling):
    """Fraction x > 0 of the step at which each rolling-sticking contact reaches its
    rolling limit |M| = lim fn (inf: none)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        stick = active & ~rolling
        g = lim * fn
        a_up = dm - lim * dfn
        x_up = np.where(stick & (a_up > 0), (g - m) / a_up, np.inf)
        a_dn = -dm - lim * dfn
        x_dn = np.where(stick & (a_dn > 0), (g + m) / a_dn, np.inf)
        inside = np.abs(m) < g * (1.0 - PATH_CONE_TOL)
        return np.where(inside, np.maximum(np.minimum(x_up, x_dn), 0.0), np.inf)


class BaseSolver:
    """Solves ``K(state) u = F`` for contact states that differ from a base state on a few
    contacts, with the base's sparse LU (one per layer) and a Woodbury correction: each
    changed contact adds its 6x6 stiffness change ``dK_c`` in low-rank form (SVD, rank 1
    for stick <-> slide, at most 4 for an open contact), and the columns of the base
    inverse at its grains' dofs (kept per grain across loads, up to ``CACHE_BYTES``).
    Up to ``lr.refine`` steps of iterative refinement against the exact ``K(state)``
    follow, while the relative residual is above ``REFINE_TOL``.

    The LU is that of ``Kb + reg D`` (as :meth:`.linear.LinearResponse.factorize`, with the
    ordering of ``BASE_LU_OPTIONS``), so the
    Woodbury solution ``u1 = M^-1 F`` of ``M = K(state) + reg D`` leaves the residual
    ``F - K(state) u1 = reg D u1``. Given also ``yd = (Kb + reg D)^-1 D y`` of the load
    (:meth:`rhs`), the first refinement step ``M^-1 reg D u1`` needs no LU solve: with
    ``u1 = y - Zu w`` it is the Woodbury correction of ``reg (yd - ZDu w)``, where the
    columns ``ZDu = (Kb + reg D)^-1 D Zu`` are kept per grain with those of the inverse.
    That is the LU refinement step in exact arithmetic; further steps, if the residual is
    still above ``REFINE_TOL``, are LU ones."""

    def __init__(self, lr: LinearResponse, active, sliding, sign, rolling=None, rsign=None):
        self.lr = lr
        C = active.size
        rolling = np.zeros(C, bool) if rolling is None else rolling
        rsign = np.zeros(C) if rsign is None else rsign
        self.base = (active.copy(), sliding.copy(), sign.copy(), rolling.copy(), rsign.copy())
        self.Kb = lr.stiffness(ContactState(active, sliding, sign, None, None, rolling, rsign))
        self.lu = spla.splu((self.Kb + sp.diags(lr.reg * lr.D)).tocsc(), **BASE_LU_OPTIONS)
        self.cols = {}

    def rhs(self, F):
        """``(y, yd)`` of a load F (ndof,): ``y = (Kb + reg D)^-1 F``, ``yd = (Kb + reg D)^-1
        D y`` (what :meth:`solve` takes)."""
        y = self.lu.solve(F)
        return y, self.lu.solve(self.lr.D * y)

    def _grain_columns(self, grains):
        """Keep, per grain g (3 dofs ``E_g``), ``Z_g = (Kb + reg D)^-1 E_g`` and
        ``(Kb + reg D)^-1 D Z_g``, both (ndof, 3)."""
        lr = self.lr
        new = [g for g in grains if g not in self.cols and lr.dof[g] >= 0]
        if new:
            if (len(self.cols) + len(new)) * 6 * lr.ndof * 8 > CACHE_BYTES:
                self.cols.clear()
            E = np.zeros((lr.ndof, 3 * len(new)))
            for k, g in enumerate(new):
                E[lr.dof[g]:lr.dof[g] + 3, 3 * k:3 * k + 3] = np.eye(3)
            Z = self.lu.solve(E)
            ZD = self.lu.solve(lr.D[:, None] * Z)
            for k, g in enumerate(new):
                self.cols[g] = (Z[:, 3 * k:3 * k + 3], ZD[:, 3 * k:3 * k + 3])

    def change(self, c, active, sliding, sign, rolling=None, rsign=None):
        """The low-rank change ``(dofs, U, V, Zu, ZDu)`` of contact c in the given state
        (``dK_c = U V^T`` on its dofs; ``Zu``, ``ZDu``: the kept columns times U), or None."""
        lr = self.lr
        dK = (lr.local_stiffness(np.array([c]), active, sliding, sign, rolling, rsign)[0]
              - lr.local_stiffness(np.array([c]), *self.base)[0])
        loc = lr._loc[c]
        ok = loc >= 0
        dK = dK[np.ix_(ok, ok)]
        if not np.any(dK):
            return None
        Us, sv, Vt = np.linalg.svd(dK)
        r = int(np.sum(sv > 1e-12 * sv[0]))
        U = Us[:, :r] * sv[:r]
        V = Vt[:r].T
        gi, gj = int(lr.ci[c]), int(lr.cj[c])
        self._grain_columns([gi, gj])
        grains = [g for g in (gi, gj) if lr.dof[g] >= 0]
        Zl = np.hstack([self.cols[g][0] for g in grains])    # (ndof, ok.sum())
        ZDl = np.hstack([self.cols[g][1] for g in grains])
        return loc[ok], U, V, Zl @ U, ZDl @ U

    def solve(self, F, y, changes):
        """u with K(state) u = F and its relative residual, given ``y``: ``(y, yd)`` of
        :meth:`rhs` (or ``y = (Kb + reg D)^-1 F`` alone: every refinement step an LU solve)
        and the contacts' changes."""
        lr = self.lr
        y, yd = y if isinstance(y, tuple) else (y, None)
        ch = [v for v in changes.values() if v is not None]
        if ch:
            Zu = np.hstack([v[3] for v in ch])
            VtZ = np.vstack([v[2].T @ Zu[v[0]] for v in ch])
            M = np.eye(Zu.shape[1]) + VtZ
            lu_m = sla.lu_factor(M, check_finite=False)
        def coef(y1):      # w with (Kb + sum U V^T)^-1 b = y1 - Zu w, y1 = Kb^-1 b (Woodbury)
            rhs = np.concatenate([v[2].T @ y1[v[0]] for v in ch])
            return sla.lu_solve(lu_m, rhs, check_finite=False)
        def apply(y1):
            return y1 - Zu @ coef(y1) if ch else y1
        def matvec(u):
            out = self.Kb @ u
            for v in ch:
                dofs, U, V = v[:3]
                out[dofs] += U @ (V.T @ u[dofs])
            return out
        steps = lr.refine
        if yd is not None and steps > 0:   # u1 = y - Zu w, then its first refinement step
            if ch:
                w = coef(y)
                u = y - Zu @ w
                d = lr.reg * (yd - np.hstack([v[4] for v in ch]) @ w)
            else:
                u, d = y, lr.reg * yd
            u = u + apply(d)
            steps -= 1
        else:
            u = apply(y)
        nF = max(np.linalg.norm(F), 1e-300)
        r = F - matvec(u)
        res = float(np.linalg.norm(r) / nF)
        for _ in range(steps):
            if res <= REFINE_TOL:
                break
            u = u + apply(self.lu.solve(r))
            r = F - matvec(u)
            res = float(np.linalg.norm(r) / nF)
        return u, res


def initial_state(lr: LinearResponse, slide_tol=LAYER_SLIDING_TOL):
    """(active, sliding, sign) at the start of a path: all contacts closed; those with
    ``fn > 0`` and mobilisation >= 1 - slide_tol on the cone, sliding in the sense of
    their ft."""
    C = lr.ci.size
    active = np.arange(C) < lr.n_static          # near pairs (lr.near_gap) start open
    sliding = active & (lr.fn > 0) & on_cone(lr.fn, lr.ft, lr.mu, slide_tol)
    return active, sliding, np.where(sliding, np.sign(lr.ft), 0.0)


def initial_rolling(lr: LinearResponse, slide_tol=LAYER_SLIDING_TOL):
    """(rolling, rsign) at the start of a path: the closed contacts with ``fn > 0`` at their
    rolling limit to ``slide_tol``, in the sense of their moment (none without rolling
    resistance)."""
    C = lr.ci.size
    if lr.roll is None:
        return np.zeros(C, bool), np.zeros(C)
    rolling = (np.arange(C) < lr.n_static) & (lr.fn > 0) & lr.roll.at_limit(lr.fn, slide_tol)
    return rolling, np.where(rolling, np.sign(lr.roll.mr), 0.0)


def path_response(lr: LinearResponse, F, *, slide_tol=LAYER_SLIDING_TOL, max_events=MAX_EVENTS,
                  max_pivots=MAX_PIVOTS, solver: "BaseSolver | None" = None):
    """Follow the response to the force ``F`` (ndof,) applied from 0 to 1 (module
    docstring). ``solver``: a :class:`BaseSolver` on :func:`initial_state` (made if not
    given; pass one to reuse its factorization for every load of a layer).
    Returns (changes, info): ``changes`` as :meth:`.linear.LinearResponse.contact_changes`
    (``dfn``, ``dft`` of the force vector on the static frame, ``dfn_spring``,
    ``dft_spring``), ``info`` with ``status`` (0 reached the load, 1 out of events, 2 no
    quasi-static branch beyond ``lam``: a mechanism, or the load stalled for
    ``STALL_EVENTS`` events), ``lam`` (load fraction reached), ``events``, ``n_slid``
    (contacts sticking at the start that slid at some point), ``n_opened``, ``n_closed``,
    ``n_sliding_end``, ``unresolved`` (states left inconsistent after ``max_pivots``),
    ``u_max`` (largest displacement of a grain, <d>), ``n_rolled`` (rolling resistance:
    contacts rolling-sticking at the start that reached their rolling limit), and with
    rolling resistance the changes' ``dmr``."""
    C = lr.ci.size
    mu = lr.mu
    active, sliding, sign = initial_state(lr, slide_tol)
    rolling, rsign = initial_rolling(lr, slide_tol)
    ro = lr.roll
    if solver is None:
        solver = BaseSolver(lr, active, sliding, sign, rolling, rsign)
    m = None if ro is None else np.where(rolling, rsign * ro.m_coef * lr.fn, ro.mr)
    acc_m = np.zeros(C)
    rolled = np.zeros(C, bool)
    was_rstick = ~rolling
    fn = lr.fn.copy()
    ft = np.where(sliding, sign * mu * fn, lr.ft)      # on the cone exactly
    gap = lr.overlap0.copy()          # overlap of open pairs (< 0: apart)
    was_stick = ~sliding
    slid = np.zeros(C, bool); opened = np.zeros(C, bool); closed = np.zeros(C, bool)
    acc_fn = np.zeros(C); acc_ft = np.zeros(C); acc_beta = np.zeros(C)
    acc_u = np.zeros(lr.ndof)
    y = solver.rhs(F)
    changes = {}
    lam = 0.0
    events = unresolved = stall = 0
    status = 1

    def update(c):
        changes[c] = solver.change(c, active, sliding, sign, rolling, rsign)

    def change_to(kind, c, dft):
        """Contact c slides on the cone (kind 1, in the sense of ft, or of its rate at the
        apex), opens (2) or closes, sticking (3); its low-rank change is updated."""
        if kind == 1:
            sliding[c] = True
            sign[c] = np.sign(ft[c]) if ft[c] != 0 else np.sign(dft[c])
            ft[c] = sign[c] * mu * fn[c]
            slid[c] |= was_stick[c]
        elif kind == 4:     # reaches its rolling limit, in the sense of M (or of its rate)
            rolling[c] = True
            rsign[c] = np.sign(m[c]) if m[c] != 0 else np.sign(dm[c])
            m[c] = rsign[c] * ro.m_coef[c] * fn[c]
            rolled[c] |= was_rstick[c]
        else:
            active[c] = kind == 3; sliding[c] = False; sign[c] = 0.0
            fn[c] = 0.0; ft[c] = 0.0; gap[c] = 0.0
            (opened if kind == 2 else closed)[c] = True
            if ro is not None:
                rolling[c] = False; rsign[c] = 0.0; m[c] = 0.0
        update(c)

    def digest():
        """Digest of everything the pivoting changes (what the next pivots depend on)."""
        h = hashlib.blake2b(digest_size=16)
        for a in (active, sliding, sign, fn, ft, gap, slid, opened, closed) + (
                () if ro is None else (rolling, rsign, m, rolled)):
            h.update(a.tobytes())
        return h.digest()

    while events < max_events:
        mechanism = False
        pivot, seen = 0, {}
        while True:
            if pivot >= max_pivots:
                unresolved += 1
                break
            if pivot >= CYCLE_CHECK_FROM:
                # a state met before at this load: the pivots from there repeat it with that
                # period (they depend on nothing else), so jump by whole periods towards
                # max_pivots: the same state and the same bits as pivoting on
                first = seen.setdefault(digest(), pivot)
                if first < pivot:
                    jump = (max_pivots - pivot) // (pivot - first) * (pivot - first)
                    seen = {}
                    if jump:
                        pivot += jump
                        continue
            pivot += 1
            u, res = solver.solve(F, y, changes)
            if (not np.isfinite(res) or res > MAX_RESIDUAL
                    or np.abs(u.reshape(-1, 3)[:, :2]).max() * (1.0 - lam) > U_MAX):
                mechanism = True
                break
            dfn, dft, dft_trial, ddelta, dbeta = _rates(lr, u, active, sliding, sign)
            c, why = _first_violation(fn, ft, mu, dfn, dft, dft_trial, ddelta, active, sliding,
                                      sign, gap)
            if ro is not None:
                dm, dm_trial = rolling_moment_rates(lr._rotation(u[None, :])[0], dfn, ro,
                                                    active, rolling, rsign)
                for c5, why5 in _first_rolling_violation(fn, m, ro.m_coef, dfn, dm, dm_trial,
                                                         active, rolling, rsign):
                    if c < 0 or c5 < c:
                        c, why = c5, why5
            if c < 0:
                break
            if why == 1:                            # slides inward: sticks
                sliding[c] = False; sign[c] = 0.0
                update(c)
            elif why == 5:                          # rolls inward: rolling sticks
                rolling[c] = False; rsign[c] = 0.0
                update(c)
            elif why == 6:                          # pushed beyond its rolling limit
                change_to(4, c, dft)
            else:                                   # 2 slides, 3 opens, 4 closes
                change_to(why - 1, c, dft)
        if mechanism:
            status = 2
            break
        x, kind = _first_event(fn, ft, mu, dfn, dft, active, sliding, gap, ddelta)
        if ro is not None:
            x_r = _rolling_event(fn, m, ro.m_coef, dfn, dm, active, rolling)
            better = x_r < x
            x[better] = x_r[better]
            kind[better] = 4
        c = int(np.argmin(x))
        step = min(float(x[c]), 1.0 - lam)
        fn = fn + step * dfn
        ft = ft + step * dft
        if ro is not None:
            m = m + step * dm
            acc_m += step * dm
        gap = np.where(active, 0.0, gap + step * ddelta)
        acc_fn += step * dfn; acc_ft += step * dft; acc_beta += step * dbeta
        acc_u += step * u
        lam += step
        if lam >= 1.0 - 1e-12 and step < float(x[c]):
            status = 0
            break
        stall = stall + 1 if step <= 1e-12 else 0
        if stall > STALL_EVENTS:
            status = 2
            break
        events += 1
        change_to(int(kind[c]), c, dft)
        if lam >= 1.0 - 1e-12:
            status = 0
            break
    out = {"dfn": acc_fn - lr.ft * acc_beta, "dft": acc_ft + lr.fn * acc_beta,
           "dfn_spring": acc_fn, "dft_spring": acc_ft}
    if ro is not None:
        out["dmr"] = acc_m
    info = {"status": status, "lam": lam, "events": events, "n_rolled": int(rolled.sum()),
            "n_slid": int(slid.sum()), "n_opened": int(opened.sum()),
            "n_closed": int(closed.sum()), "n_sliding_end": int((active & sliding).sum()),
            "unresolved": unresolved,
            "u_max": float(np.abs(acc_u.reshape(-1, 3)[:, :2]).max())}
    return out, info


def path_loads(lr: LinearResponse, grains, thetas, F0):
    """:func:`path_response` to ``F0 (sin theta, -cos theta)`` on each grain, each theta
    (degrees), with one :class:`BaseSolver` for all. Returns (changes dict of arrays
    (n_grains, n_theta, C), residual (n_grains, n_theta): zeros, not recorded on the path
    (a state above ``MAX_RESIDUAL`` ends it), info dict of (n_grains, n_theta) arrays:
    the ``info`` of :func:`path_response`)."""
    F = lr.load_vectors(grains, thetas, F0)
    G, T = np.size(grains), np.size(thetas)
    C = lr.ci.size
    ch = {k: np.empty((G * T, C)) for k in lr.change_keys()}
    res = np.zeros(G * T)
    keys = ("status", "events", "n_slid", "n_opened", "n_closed", "n_sliding_end", "unresolved")
    keys += ("n_rolled",) if lr.roll is not None else ()
    info = {k: np.empty(G * T, np.int64) for k in keys}
    info["lam"] = np.empty(G * T); info["u_max"] = np.empty(G * T)
    solver = BaseSolver(lr, *initial_state(lr), *initial_rolling(lr))
    for k in range(G * T):
        c1, i1 = path_response(lr, F[:, k], solver=solver)
        for key in ch:
            ch[key][k] = c1[key]
        for key in info:
            info[key][k] = i1[key]
    return ({k: v.reshape(G, T, C) for k, v in ch.items()}, res.reshape(G, T),
            {k: v.reshape(G, T) for k, v in info.items()})


class IncrementalSolver(LinearSolver):
    """Method ``"incremental"``: the quasi-static Coulomb path to F0 (module docstring) on
    the network of :class:`.linear.LinearResponse` with the near pairs; a (load, theta)
    with no such path (``path_status != 0``) has no response."""
    name = "incremental"
    near_gap = NEAR_GAP

    def changes(self, load_grains, thetas, F0):
        return path_loads(self.lr, load_grains, thetas, F0)

    def diagnostics(self, ch, it) -> dict:
        out = {} if "n_rolled" not in it else {
            "n_rolled": ("contacts below their rolling limit before that reached it on the "
                         "path", "1", it["n_rolled"])}
        return out | {
            "n_sliding": ("contacts treated as sliding (incremental: at the end)", "1",
                          it["n_sliding_end"]),
            "path_status": ("0: the path reached F0; 1: out of events; 2: no quasi-static "
                            "branch beyond path_lam (a mechanism, or the load stalled): such a "
                            "load's profiles are NaN and left out of the ensemble", "1",
                            it["status"]),
            "path_lam": ("fraction of F0 the quasi-static path reached", "1", it["lam"]),
            "path_events": ("contact state changes along the path", "1", it["events"]),
            "n_slid": ("contacts sticking before that slid on the path", "1", it["n_slid"]),
            "n_opened": ("contacts opened on the path", "1", it["n_opened"]),
            "n_closed": ("contacts closed on the path (opened ones again, or pairs apart by "
                         "less than near_gap in the static layer)", "1", it["n_closed"]),
            "u_max": ("largest displacement of a grain on the path", "<d>", it["u_max"]),
            "path_unresolved": ("states on the path left inconsistent after MAX_PIVOTS state "
                                "changes at one load (0 in every layer measured but the "
                                "synthetic ones)", "1", it["unresolved"]),
        }

    def layer_attrs(self) -> dict:
        out = super().layer_attrs()
        out["near_gap"] = float(NEAR_GAP)
        out["n_near_pairs"] = int(self.lr.ci.size - self.lr.n_static)
        return out

    def stored_forces(self, ch):
        return None

    def valid(self, it, F0):
        ok = it["status"] == 0
        if not ok.all():
            log.warning("%d of %d (load, theta) pairs have no quasi-static path to F0 = %g "
                        "(the layer would rearrange there); they are left out",
                        (~ok).sum(), ok.size, F0)
        return ok
