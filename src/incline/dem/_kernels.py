"""Numba kernels of the DEM: neighbour lists, contact forces, integration.

Struct-of-arrays, reduced units, simulation frame (x downhill and periodic with period L,
y up). No Python objects inside. Every kernel is deterministic: each grain's force is the
sum of its contacts in a fixed order (by partner index), so results are bit-identical
whatever the number of threads and whenever the neighbour list was rebuilt.

Contact law: see ``params.py``. For pair p = (i, j), i < j, branch l = r_j - r_i
(nearest image), n = l/|l|, t = (-n_y, n_x):
    force on j:  F = f_n n + f_t t,  force on i: -F,
    torque on i and on j: -R_i f_t and -R_j f_t.
With rolling resistance (mu_r > 0, ``params.py``), the pair's rolling moment M adds
torque +M on j and -M on i. The force kernels take the rolling inputs (xr, pmr, kr, mu_r);
without rolling resistance the engine passes xr = pmr = None, and numba's dead-branch
pruning of ``is None`` tests removes the rolling code at compile time: that specialisation
is the model without rolling resistance, the same operations, at the same speed.
"""
from __future__ import annotations

import math
import types

import numpy as np
from numba import njit, prange

from ..config import NUMBA_OPTS

# status codes returned by run_kernel
RUN_DONE = 0
RUN_STATIC = 1
RUN_REBUILD = 2
ERR_NAN = -1
ERR_OVERLAP = -2
ERR_BOX = -3


@njit(inline="always", **NUMBA_OPTS)
def _min_image(dx, L):
    """Nearest periodic image of a separation |dx| < 1.5 L: the same result as
    dx - L * rint(dx / L) there (L / 2 is exact; ties stay unshifted), without a division."""
    h = 0.5 * L
    if dx > h:
        return dx - L
    if dx < -h:
        return dx + L
    return dx


@njit(**NUMBA_OPTS)
def _within_cutoff(x, y, radius, L, skin, i, j):
    dx = x[j] - x[i]
    dx = _min_image(dx, L)
    dy = y[j] - y[i]
    rc = radius[i] + radius[j] + skin
    return dx * dx + dy * dy < rc * rc


@njit(**NUMBA_OPTS)
def build_pairs(x, y, radius, fixed, L, skin):
    """Verlet pair list: all i < j, not both fixed, with centre distance < R_i + R_j + skin.

    Cell list of side >= max diameter + skin, periodic along x, covering the grains'
    actual y range (grains high above the layer only add empty rows); the grains are
    sorted by cell (a counting sort, by index within a cell), so that each cell's grains
    are scanned as one contiguous run from the first of index > i (a linked list of the
    cells' grains, a test j > i per candidate and an integer modulo per cell made it 1.3-1.5x
    slower; benchmarks/dem_profile.py). Pairs sorted by (i, j). Falls back to the O(N^2)
    loop when fewer than 3 cells fit along x.
    """
    n = x.shape[0]
    rmax = 0.0
    ymin = np.inf
    ymax = -np.inf
    for i in range(n):
        if radius[i] > rmax:
            rmax = radius[i]
        if y[i] < ymin:
            ymin = y[i]
        if y[i] > ymax:
            ymax = y[i]
    cut = 2.0 * rmax + skin
    ncx = int(L / cut)
    # candidate partners per grain, collected into a growing buffer
    cap = 8 * n + 16
    pi = np.empty(cap, np.int64)
    pj = np.empty(cap, np.int64)
    m = 0
    if ncx < 3:
        for i in range(n):
            for j in range(i + 1, n):
                if fixed[i] and fixed[j]:
                    continue
                if _within_cutoff(x, y, radius, L, skin, i, j):
                    if m == pi.shape[0]:
                        pi = np.concatenate((pi, np.empty(m, np.int64)))
                        pj = np.concatenate((pj, np.empty(m, np.int64)))
                    pi[m] = i
                    pj[m] = j
                    m += 1
        return pi[:m].copy(), pj[:m].copy()
    cwx = L / ncx
    ncy = int((ymax - ymin) / cut) + 1
    ncell = ncx * ncy
    cx = np.empty(n, np.int64)
    cy = np.empty(n, np.int64)
    start = np.zeros(ncell + 1, np.int64)
    for i in range(n):
        ix = int(x[i] / cwx)
        if ix >= ncx:
            ix = ncx - 1
        if ix < 0:
            ix = 0
        iy = int((y[i] - ymin) / cut)
        if iy >= ncy:
            iy = ncy - 1
        cx[i] = ix
        cy[i] = iy
        start[iy * ncx + ix + 1] += 1
    for c in range(ncell):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    grain = np.empty(n, np.int64)   # grains by cell, in index order within a cell
    sx = np.empty(n)
    sy = np.empty(n)
    sr = np.empty(n)
    sf = np.empty(n, np.uint8)
    for i in range(n):
        c = cy[i] * ncx + cx[i]
        k = fill[c]
        fill[c] += 1
        grain[k] = i
        sx[k] = x[i]
        sy[k] = y[i]
        sr[k] = radius[i]
        sf[k] = fixed[i]
    buf = np.empty(64, np.int64)
    for i in range(n):
        nb = 0
        xi_ = x[i]
        yi_ = y[i]
        ri_ = radius[i]
        fi_ = fixed[i]
        for ddy in range(-1, 2):
            jy = cy[i] + ddy
            if jy < 0 or jy >= ncy:
                continue
            for ddx in range(-1, 2):
                jx = cx[i] + ddx   # periodic along x (ncx >= 3): no integer division
                if jx < 0:
                    jx += ncx
                elif jx >= ncx:
                    jx -= ncx
                c = jy * ncx + jx
                k0 = start[c]
                k1 = start[c + 1]
                while k0 < k1 and grain[k0] <= i:   # a cell's grains are in index order
                    k0 += 1
                for k in range(k0, k1):
                    j = grain[k]
                    if not (fi_ and sf[k]):
                        ddx_ = _min_image(sx[k] - xi_, L)
                        ddy_ = sy[k] - yi_
                        rc = ri_ + sr[k] + skin
                        if ddx_ * ddx_ + ddy_ * ddy_ < rc * rc:
                            if nb == buf.shape[0]:
                                buf = np.concatenate((buf, np.empty(nb, np.int64)))
                            buf[nb] = j
                            nb += 1
        for a in range(1, nb):  # insertion sort of the few partners, in place
            v = buf[a]
            b = a - 1
            while b >= 0 and buf[b] > v:
                buf[b + 1] = buf[b]
                b -= 1
            buf[b + 1] = v
        if m + nb > pi.shape[0]:
            newcap = 2 * (m + nb)
            pi2 = np.empty(newcap, np.int64)
            pj2 = np.empty(newcap, np.int64)
            pi2[:m] = pi[:m]
            pj2[:m] = pj[:m]
            pi = pi2
            pj = pj2
        for k in range(nb):
            pi[m] = i
            pj[m] = buf[k]
            m += 1
    return pi[:m].copy(), pj[:m].copy()


@njit(**NUMBA_OPTS)
def carry_history(old_i, old_j, old_xi, new_i, new_j):
    """Tangential springs of the new pair list, copied from the old one (both sorted)."""
    xi = np.zeros(new_i.shape[0])
    a = 0
    nold = old_i.shape[0]
    for b in range(new_i.shape[0]):
        while a < nold and (old_i[a] < new_i[b] or (old_i[a] == new_i[b] and old_j[a] < new_j[b])):
            a += 1
        if a < nold and old_i[a] == new_i[b] and old_j[a] == new_j[b]:
            xi[b] = old_xi[a]
    return xi


@njit(**NUMBA_OPTS)
def build_csr(n, pi, pj):
    """For each grain, its pairs in order of partner index: (ptr, pair, sign).

    sign = +1 when the grain is j of the pair (it receives +F), -1 when it is i.
    """
    cnt = np.zeros(n + 1, np.int64)
    for p in range(pi.shape[0]):
        cnt[pi[p] + 1] += 1
        cnt[pj[p] + 1] += 1
    for g in range(n):
        cnt[g + 1] += cnt[g]
    fill = cnt[:-1].copy()
    pair = np.empty(2 * pi.shape[0], np.int64)
    sign = np.empty(2 * pi.shape[0], np.float64)
    for p in range(pi.shape[0]):
        i = pi[p]
        j = pj[p]
        pair[fill[i]] = p
        sign[fill[i]] = -1.0
        fill[i] += 1
        pair[fill[j]] = p
        sign[fill[j]] = 1.0
        fill[j] += 1
    return cnt, pair, sign


@njit(**NUMBA_OPTS)
def pair_eta(pi, pj, mass, fixed, eta_coef):
    """Normal viscous coefficient eta = eta_coef * sqrt(m_eff) of each pair."""
    out = np.empty(pi.shape[0])
    for p in range(pi.shape[0]):
        mi = mass[pi[p]]
        mj = mass[pj[p]]
        if fixed[pi[p]]:
            me = mj
        elif fixed[pj[p]]:
            me = mi
        else:
            me = mi * mj / (mi + mj)
        out[p] = eta_coef * math.sqrt(me)
    return out


@njit(inline="always", **NUMBA_OPTS)
def _rolling_law(i, j, w, radius, fn, r, kr, mu_r, dt, update_history):
    """Rolling spring-dashpot-slider of one pair in contact (mu_r > 0): (M, new rolling
    displacement).

    Rolling velocity v_r = R_eff (w_j - w_i), R_eff = R_i R_j / (R_i + R_j) (LAMMPS
    ``rolling sds``: R_eff (omega_i - omega_j) x n_ij, n_ij from j to i, written on our t);
    the displacement r (length, along t, turning with the contact) advances by v_r dt when
    update_history; spring "force" f_r = -kr r capped at |f_r| <= mu_r fn, r rescaled to
    -f_r / kr at the cap; moment M = R_eff f_r (torque +M on j, -M on i), <m> g <d>.
    """
    reff = radius[i] * radius[j] / (radius[i] + radius[j])
    if update_history:
        r += reff * (w[j] - w[i]) * dt
    fr = -kr * r
    frmax = mu_r * fn
    if fr > frmax:
        fr = frmax
        r = -fr / kr
    elif fr < -frmax:
        fr = -frmax
        r = -fr / kr
    return reff * fr, r


@njit(inline="always", **NUMBA_OPTS)
def _pair_law(i, j, x, y, vx, vy, w, radius, s, eta_p, kn, kt, mu, dt, L, update_history,
              max_overlap_frac):
    """Contact law of one pair: (F_x, F_y on j, f_t, f_n, new spring, too deep?, touching?).

    The spring advances by v_t dt when update_history and is rescaled on sliding; a pair
    out of contact gets zero forces and (with update_history) a zero spring.
    """
    dx = x[j] - x[i]
    dx = _min_image(dx, L)
    dy = y[j] - y[i]
    rs = radius[i] + radius[j]
    r2 = dx * dx + dy * dy
    if r2 >= rs * rs:
        return 0.0, 0.0, 0.0, 0.0, (0.0 if update_history else s), False, False
    r = math.sqrt(r2)
    nx = dx / r
    ny = dy / r
    delta = rs - r
    rmin = radius[i] if radius[i] < radius[j] else radius[j]
    deep = delta > max_overlap_frac * rmin
    dvx = vx[j] - vx[i]
    dvy = vy[j] - vy[i]
    vn = dvx * nx + dvy * ny
    vt = -dvx * ny + dvy * nx - (radius[i] * w[i] + radius[j] * w[j])
    fn = kn * delta - eta_p * vn
    if fn < 0.0:
        fn = 0.0
    if update_history:
        s += vt * dt
    ft = -kt * s
    fmax = mu * fn
    if ft > fmax:
        ft = fmax
        s = -ft / kt if kt > 0.0 else 0.0
    elif ft < -fmax:
        ft = -fmax
        s = -ft / kt if kt > 0.0 else 0.0
    return fn * nx - ft * ny, fn * ny + ft * nx, ft, fn, s, deep, True


@njit(parallel=True, **NUMBA_OPTS)
def pair_forces(x, y, vx, vy, w, radius, pi, pj, xi, eta, pfx, pfy, pft, pfn,
                kn, kt, mu, dt, L, update_history, max_overlap_frac, bad, xr, pmr, kr, mu_r):
    """Contact force of every pair (force on j; see module docstring), stored per pair;
    with mu_r > 0 also its rolling moment pmr (torque on j) and rolling displacement xr.

    bad[0] receives a pair whose overlap exceeds max_overlap_frac times the smaller
    radius (-1 if none).
    """
    upi = pi.view(np.uint64)   # unsigned grain indices (see _pair_sums)
    upj = pj.view(np.uint64)
    for p in prange(pi.shape[0]):
        fxp, fyp, ft, fn, sp, deep, touch = _pair_law(upi[p], upj[p], x, y, vx, vy, w, radius,
                                                      xi[p], eta[p], kn, kt, mu, dt, L,
                                                      update_history, max_overlap_frac)
        if deep:
            bad[0] = p
        if update_history:
            xi[p] = sp
        pfx[p] = fxp
        pfy[p] = fyp
        pft[p] = ft
        pfn[p] = fn
        if xr is not None:
            if touch:
                mr, rr = _rolling_law(upi[p], upj[p], w, radius, fn, xr[p], kr, mu_r, dt,
                                      update_history)
            else:
                mr, rr = 0.0, 0.0
            pmr[p] = mr
            if update_history:
                xr[p] = rr


@njit(**NUMBA_OPTS)
def _pair_sums(x, y, vx, vy, w, radius, pi, pj, xi, eta, pft, pfn, kn, kt, mu, dt, L,
               update_history, max_overlap_frac, bad, fx, fy, tq, rt, xr, pmr, kr, mu_r):
    """The pair loop of pair_forces_scatter (one thread): every pair's contact law (pft, pfn,
    springs; pmr, xr with mu_r > 0), and per grain the sums of its contact forces (fx, fy)
    and of its pairs' f_t (tq), and with mu_r > 0 its rolling moments (rt, unused without),
    each in order of partner index. Gravity, external forces and the lever arm are the
    caller's (grain_pass with total=True)."""
    n = radius.shape[0]
    for g in range(n):
        fx[g] = 0.0
        fy[g] = 0.0
        tq[g] = 0.0
        if xr is not None:
            rt[g] = 0.0
    h = 0.5 * L
    upi = pi.view(np.uint64)   # unsigned grain indices: no negative-index wraparound code
    upj = pj.view(np.uint64)   # at each of the ~20 indexings of a pair (touching pairs -20 %)
    for p in range(pi.shape[0]):
        # _pair_law written out: through the helper (a tuple returned per pair) this loop
        # took 15-20 % longer (benchmarks/dem_profile.py); same operations in the same order
        i = upi[p]
        j = upj[p]
        dx = x[j] - x[i]
        if dx > h:
            dx -= L
        elif dx < -h:
            dx += L
        dy = y[j] - y[i]
        rs = radius[i] + radius[j]
        r2 = dx * dx + dy * dy
        if r2 >= rs * rs:
            if update_history:
                xi[p] = 0.0
            pft[p] = 0.0
            pfn[p] = 0.0
            if xr is not None:
                pmr[p] = 0.0
                if update_history:
                    xr[p] = 0.0
            continue
        r = math.sqrt(r2)
        nx = dx / r
        ny = dy / r
        delta = rs - r
        rmin = radius[i] if radius[i] < radius[j] else radius[j]
        if delta > max_overlap_frac * rmin:
            bad[0] = p
        dvx = vx[j] - vx[i]
        dvy = vy[j] - vy[i]
        vn = dvx * nx + dvy * ny
        vt = -dvx * ny + dvy * nx - (radius[i] * w[i] + radius[j] * w[j])
        fn = kn * delta - eta[p] * vn
        if fn < 0.0:
            fn = 0.0
        s = xi[p]
        if update_history:
            s += vt * dt
        ft = -kt * s
        fmax = mu * fn
        if ft > fmax:
            ft = fmax
            s = -ft / kt if kt > 0.0 else 0.0
        elif ft < -fmax:
            ft = -fmax
            s = -ft / kt if kt > 0.0 else 0.0
        if update_history:
            xi[p] = s
        pft[p] = ft
        pfn[p] = fn
        fxp = fn * nx - ft * ny
        fyp = fn * ny + ft * nx
        fx[i] -= fxp
        fy[i] -= fyp
        fx[j] += fxp
        fy[j] += fyp
        tq[i] += ft
        tq[j] += ft
        if xr is not None:
            mr, rr = _rolling_law(i, j, w, radius, fn, xr[p], kr, mu_r, dt, update_history)
            pmr[p] = mr
            if update_history:
                xr[p] = rr
            rt[i] -= mr
            rt[j] += mr


@njit(**NUMBA_OPTS)
def pair_forces_scatter(x, y, vx, vy, w, radius, mass, pi, pj, xi, eta, pft, pfn, kn, kt, mu,
                        dt, L, update_history, max_overlap_frac, bad, gx, gy, extfx, extfy,
                        fx, fy, tq, xr, pmr, kr, mu_r):
    """One-thread fusion of pair_forces and accumulate, bit-identical to them.

    Pairs are sorted by (i, j), so scanning them in order adds each grain's contacts in
    order of partner index, as accumulate's CSR does; the sums start at zero and gravity
    and external forces are added last, as there (rolling moments, mu_r > 0: summed apart
    and added after the tangential torque, as there).
    """
    n = radius.shape[0]
    rt = np.zeros(n if xr is not None else 0)
    _pair_sums(x, y, vx, vy, w, radius, pi, pj, xi, eta, pft, pfn, kn, kt, mu, dt, L,
               update_history, max_overlap_frac, bad, fx, fy, tq, rt, xr, pmr, kr, mu_r)
    # totals only: the kick and drift arguments are not read (placeholders of their types)
    fixed = np.zeros(n, np.uint8)
    img = np.zeros(0, np.int64)
    flags = np.zeros(3, np.int64)
    grain_pass_serial(x, y, vx, vy, w, fx, fy, tq, rt, xr, radius, mass, mass, mass, fixed,
                      img, x, y, gx, gy, extfx, extfy, dt, L, 0.0, 0.0, 0.0, 0.0, flags,
                      True, None, None)


@njit(parallel=True, **NUMBA_OPTS)
def accumulate(radius, mass, ptr, pair, sign, pfx, pfy, pft, gx, gy, extfx, extfy, fx, fy, tq,
               pmr, mu_r):
    """Net force (contacts + gravity + external) and torque on every grain (with mu_r > 0
    the rolling moments: +pmr on j, -pmr on i)."""
    n = radius.shape[0]
    for g in prange(n):
        sx = 0.0
        sy = 0.0
        st = 0.0
        sr = 0.0
        for k in range(ptr[g], ptr[g + 1]):
            p = pair[k]
            sx += sign[k] * pfx[p]
            sy += sign[k] * pfy[p]
            st += pft[p]
            if pmr is not None:
                sr += sign[k] * pmr[p]
        fx[g] = sx + mass[g] * gx + extfx[g]
        fy[g] = sy + mass[g] * gy + extfy[g]
        if pmr is not None:
            tq[g] = -radius[g] * st + sr
        else:
            tq[g] = -radius[g] * st


def _grain_pass(x, y, vx, vy, w, fx, fy, tq, rt, xr, radius, mass, inv_mass, inv_inertia, fixed,
                img, xb, yb, gx, gy, extfx, extfy, dt, L, gamma, y_lo, y_hi, skin, flags,
                total, final, drift):
    """One pass over the grains doing, for each, the stages asked for (``total``,
    ``final``, ``drift``: True to do it, None to skip it; like xr = None, a None is
    compiled out, so that each combination is its own plain loop):

    * total: its net force and torque from its contact sums (_pair_sums): fx += m gx +
      extfx, fy += m gy + extfy (gravity and external force added last), tq = -R tq
      (+ rt, its rolling moments, when xr is not None);
    * final (mobile grains): the second half kick of velocity Verlet, v += (dt/2)(F/m -
      gamma v), w += (dt/2)(T/I - gamma w) (damping on the half-step velocity);
    * drift (mobile grains): the first half of a velocity-Verlet step: the same half kick,
      then a drift of dt, x wrapped into [0, L) and its image counter updated. flags[0]:
      grains whose displacement since the last list build (xb, yb) exceeds skin/2;
      flags[1]: a NaN grain (index + 1); flags[2]: a grain out of [y_lo, y_hi] (index + 1).

    Global viscous damping -gamma m v (-gamma I w) acts in the kicks (gamma = 0 outside
    relaxation); accelerations are forces times the inverse mass (inertia): a division per
    grain and component took 3/4 of the kicks' time. Compiled twice: ``grain_pass``
    (parallel) and ``grain_pass_serial`` (one thread, no parallel launch). Measured
    (benchmarks/dem_profile.py): one stage per call is fastest (doing several in one pass
    was 2-3x slower than the separate passes), and the body must stay a plain loop
    (inlined per-grain helpers taking the arrays made it 8x slower: reference counting of
    the arrays in the loop).
    """
    hdt = 0.5 * dt
    lim = 0.25 * skin * skin
    moved = 0
    for g in prange(x.shape[0]):
        if total is not None:
            fx[g] = fx[g] + mass[g] * gx + extfx[g]
            fy[g] = fy[g] + mass[g] * gy + extfy[g]
            if xr is not None:
                tq[g] = -radius[g] * tq[g] + rt[g]
            else:
                tq[g] = -radius[g] * tq[g]
        if fixed[g]:
            continue
        if final is not None:
            vx[g] += hdt * (fx[g] * inv_mass[g] - gamma * vx[g])
            vy[g] += hdt * (fy[g] * inv_mass[g] - gamma * vy[g])
            w[g] += hdt * (tq[g] * inv_inertia[g] - gamma * w[g])
        if drift is not None:
            vx[g] += hdt * (fx[g] * inv_mass[g] - gamma * vx[g])
            vy[g] += hdt * (fy[g] * inv_mass[g] - gamma * vy[g])
            w[g] += hdt * (tq[g] * inv_inertia[g] - gamma * w[g])
            xn = x[g] + dt * vx[g]
            if xn >= L:
                xn -= L
                img[g] += 1
            elif xn < 0.0:
                xn += L
                img[g] -= 1
            x[g] = xn
            y[g] += dt * vy[g]
            if not (math.isfinite(x[g]) and math.isfinite(y[g]) and math.isfinite(w[g])):
                flags[1] = g + 1
            elif y[g] < y_lo or y[g] > y_hi:
                flags[2] = g + 1
            ddx = x[g] - xb[g]
            ddx = _min_image(ddx, L)
            ddy = y[g] - yb[g]
            if ddx * ddx + ddy * ddy > lim:
                moved += 1
    if drift is not None:
        flags[0] = moved


def _renamed(f, name):
    """A copy of function f under another name (numba caches compiled code by name: the
    parallel and the one-thread compilation of one function need two)."""
    c = types.FunctionType(f.__code__, f.__globals__, name, f.__defaults__, f.__closure__)
    c.__qualname__ = name
    c.__doc__ = f.__doc__
    return c


grain_pass = njit(parallel=True, **NUMBA_OPTS)(_renamed(_grain_pass, "grain_pass"))
grain_pass_serial = njit(**NUMBA_OPTS)(_renamed(_grain_pass, "grain_pass_serial"))


@njit(**NUMBA_OPTS)
def equilibrium_measures(fx, fy, tq, vx, vy, w, mass, inertia, radius, fixed, g):
    """(max |F|/(m g), max |T|/(m g R), kinetic energy per mobile grain) over mobile grains.

    F and T are the unbalanced force and torque without the global damping term.
    """
    fmax = 0.0
    tmax = 0.0
    ke = 0.0
    nm = 0
    for i in range(fx.shape[0]):
        if fixed[i]:
            continue
        nm += 1
        wgt = mass[i] * g
        f = math.sqrt(fx[i] * fx[i] + fy[i] * fy[i]) / wgt
        t = abs(tq[i]) / (wgt * radius[i])
        if f > fmax:
            fmax = f
        if t > tmax:
            tmax = t
        ke += 0.5 * mass[i] * (vx[i] * vx[i] + vy[i] * vy[i]) + 0.5 * inertia[i] * w[i] * w[i]
    if nm > 0:
        ke /= nm
    return fmax, tmax, ke


@njit(inline="always", **NUMBA_OPTS)
def _static_check(fx, fy, tq, vx, vy, w, mass, inertia, radius, fixed, g, force_tol, ke_tol,
                  held, out):
    """One check of the static criterion: out[:3] = (max |F|/(m g), max |T|/(m g R),
    KE per mobile grain); returns the new count of consecutive checks that held."""
    fm, tm, ke = equilibrium_measures(fx, fy, tq, vx, vy, w, mass, inertia, radius, fixed, g)
    out[0] = fm
    out[1] = tm
    out[2] = ke
    if fm < force_tol and tm < force_tol and ke < ke_tol:
        return held + 1
    return 0


@njit(**NUMBA_OPTS)
def run_kernel(nsteps, x, y, vx, vy, w, fx, fy, tq, img, radius, mass, inertia, fixed,
               extfx, extfy, xb, yb, pi, pj, xi, eta, ptr, pair, sign, pfx, pfy, pft, pfn,
               kn, kt, mu, dt, L, gx, gy, gamma, skin, y_lo, y_hi, max_overlap_frac,
               check_every, force_tol, ke_tol, hold_checks, held, midstep, step0, serial, out,
               xr, pmr, kr, mu_r):
    """Advance up to nsteps velocity-Verlet steps with the given pair list.

    Forces fx, fy, tq must be those of the current state on entry (they are on exit).
    Returns (status, steps done, consecutive static checks). Stops early with
    RUN_REBUILD right after the drift in which a grain moved more than skin/2 since the
    list was built: the caller rebuilds the list and calls again with midstep=True, which
    completes that step (forces, second kick) before going on. RUN_STATIC when
    the static criterion held for hold_checks consecutive checks (hold_checks <= 0
    disables it; checks fall on global steps step0 + s + 1 that are multiples of
    check_every, so they do not depend on when lists are rebuilt), or an error code.
    out receives [fmax, tmax, ke, bad grain/pair]. serial selects the one-thread path:
    the fused force kernel (pair_forces_scatter's halves) and grain_pass_serial, plain
    loops without the parallel kernels' launches, which cost about 3 us a step whatever
    the size, most of the step of a GG drop region of 20-60 grains; bit-identical to the
    parallel path. xr, pmr, kr, mu_r: the rolling resistance (xr = pmr = None without it).
    """
    flags = np.zeros(3, np.int64)
    bad = -np.ones(1, np.int64)
    inv_mass = 1.0 / mass
    inv_inertia = 1.0 / inertia
    rt = np.zeros(x.shape[0] if serial and xr is not None else 0)
    g = math.sqrt(gx * gx + gy * gy)
    if g == 0.0:
        g = 1.0
    for s in range(nsteps):
        if s > 0 or not midstep:
            if serial:
                grain_pass_serial(x, y, vx, vy, w, fx, fy, tq, rt, xr, radius, mass, inv_mass,
                                  inv_inertia, fixed, img, xb, yb, gx, gy, extfx, extfy, dt, L,
                                  gamma, y_lo, y_hi, skin, flags, None, None, True)
            else:
                grain_pass(x, y, vx, vy, w, fx, fy, tq, rt, xr, radius, mass, inv_mass,
                           inv_inertia, fixed, img, xb, yb, gx, gy, extfx, extfy, dt, L, gamma,
                           y_lo, y_hi, skin, flags, None, None, True)
            if flags[1] > 0:
                out[3] = flags[1] - 1
                return ERR_NAN, s, held
            if flags[2] > 0:
                out[3] = flags[2] - 1
                return ERR_BOX, s, held
            if flags[0] > 0:
                return RUN_REBUILD, s, held
        if serial:   # pair_forces_scatter's two halves, the totals before the overlap test
            _pair_sums(x, y, vx, vy, w, radius, pi, pj, xi, eta, pft, pfn, kn, kt, mu, dt, L,
                       True, max_overlap_frac, bad, fx, fy, tq, rt, xr, pmr, kr, mu_r)
            grain_pass_serial(x, y, vx, vy, w, fx, fy, tq, rt, xr, radius, mass, inv_mass,
                              inv_inertia, fixed, img, xb, yb, gx, gy, extfx, extfy, dt, L,
                              gamma, y_lo, y_hi, skin, flags, True, None, None)
        else:
            pair_forces(x, y, vx, vy, w, radius, pi, pj, xi, eta, pfx, pfy, pft, pfn,
                        kn, kt, mu, dt, L, True, max_overlap_frac, bad, xr, pmr, kr, mu_r)
        if bad[0] >= 0:
            out[3] = bad[0]
            return ERR_OVERLAP, s + 1, held
        if serial:
            grain_pass_serial(x, y, vx, vy, w, fx, fy, tq, rt, xr, radius, mass, inv_mass,
                              inv_inertia, fixed, img, xb, yb, gx, gy, extfx, extfy, dt, L,
                              gamma, y_lo, y_hi, skin, flags, None, True, None)
        else:
            accumulate(radius, mass, ptr, pair, sign, pfx, pfy, pft, gx, gy, extfx, extfy,
                       fx, fy, tq, pmr, mu_r)
            grain_pass(x, y, vx, vy, w, fx, fy, tq, rt, xr, radius, mass, inv_mass,
                       inv_inertia, fixed, img, xb, yb, gx, gy, extfx, extfy, dt, L, gamma,
                       y_lo, y_hi, skin, flags, None, True, None)
        if hold_checks > 0 and (step0 + s + 1) % check_every == 0:
            held = _static_check(fx, fy, tq, vx, vy, w, mass, inertia, radius, fixed, g,
                                 force_tol, ke_tol, held, out)
            if held >= hold_checks:
                return RUN_STATIC, s + 1, held
    return RUN_DONE, nsteps, held
