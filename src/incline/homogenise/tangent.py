"""Elastic tensor of a static layer from its tangent stiffness: homogeneous strain on a bulk
window, affine boundary, non-affine relaxation inside, Love-Weber stress.

Frame and signs (docs/conventions.md). The computation runs in the simulation frame
``(x, y)``; the result is given in the analysis frame ``(n, t)`` (``t = x``, ``n = -y``):
a component with an odd number of ``n`` indices changes sign.

Contact model: that of the linear response (:class:`incline.response.linear.LinearResponse`,
used read-only through ``local_stiffness``): the 6x6 tangent block ``K_c`` of every contact
over ``(u_i, phi_i, u_j, phi_j)``, in the layer's initial contact state (quasi-sliding
contacts on the Coulomb cone, the rest sticking; the existing forces turning with the
contact frame). The change of the force of i on j is ``-(K_c q_c)[3:5]`` (translations of
j), where ``q_c`` is the contact's displacement 6-vector; ``K_c`` depends only on relative
translations, so the affine part of a contact is ``q_aff = (0, 0, 0, eps l, 0)`` with
``l`` its branch vector (nearest periodic image: the affine field needs no periodic
displacement).

Window: grains whose depth ``n = y_surface - y`` lies in ``[window[0] h, window[1] h]``
have free translations; all other grains (the top of the layer, the bottom and the
substrate) follow the affine displacement ``u = eps r`` exactly (their fluctuation is
zero). Rotations of every mobile grain are free. The fluctuation solves
``K_ff u_f = -sum_c L_c^T K_c q_aff`` (regularised as the linear response, ``reg`` times
``kn`` on translations and ``kn R^2`` on rotations, then refined against the
unregularised matrix). The stress change (compression positive) is the Love-Weber sum
over the measurement band ``[window[0] h + margin, window[1] h - margin]`` (or ``band``,
fractions of h inside the window, for a depth profile):

    dsigma_ab = (1 / (L b)) sum_c w_c dF_a l_b ,

``w_c`` the fraction of the branch segment of contact c inside the band, ``b`` its
thickness. For the three unit strains ``eps_xx``, ``eps_yy``, ``gamma_xy = 2 eps_xy``
this gives the stiffness ``C = -dsigma / d eps`` (tension-positive, Voigt with engineering
shear), symmetrized in its shear stress (``(sigma_xy + sigma_yx) / 2``; the difference is
reported). Affine boundaries make the estimate an upper bound that converges as the band
moves away from them (margin).
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..layer import surface_and_base, validate_layer

WINDOW = (0.15, 0.85)      # relaxed band, fractions of h below the free surface
MARGIN = 2.0               # <d> between the relaxed band's edges and the measured band
TAPER = 2.0                # <d>: raised-cosine edges of the measured band's weight
REFINE = 3
# sim-frame strains: eps_xx, eps_yy, gamma_xy (engineering)
_STRAINS = np.array([[[1.0, 0.0], [0.0, 0.0]],
                     [[0.0, 0.0], [0.0, 1.0]],
                     [[0.0, 0.5], [0.5, 0.0]]])


def _taper_antiderivative(y, y_lo, y_hi, taper):
    """W(y) = int_{-inf}^y w: w is 1 on [y_lo + taper, y_hi - taper], a raised cosine
    from 0 to 1 over ``taper`` at each end, 0 outside."""
    y = np.asarray(y, float)
    k = np.pi / taper

    def ramp(u):           # int_0^u (1 - cos(k s)) / 2 ds, u in [0, taper]
        return 0.5 * u - np.sin(k * u) / (2 * k)

    u1 = np.clip(y - y_lo, 0.0, taper)
    mid = np.clip(y - y_lo - taper, 0.0, y_hi - y_lo - 2 * taper)
    u2 = np.clip(y - (y_hi - taper), 0.0, taper)
    return ramp(u1) + mid + (u2 - ramp(u2))


def segment_weights(y0, ly, y_lo, y_hi, taper):
    """Mean of the band weight w(y) (raised-cosine edges of width ``taper``) along each
    segment ``y0 + s ly``, s in [0, 1], and the band's integral ``int w dy``."""
    W = lambda y: _taper_antiderivative(y, y_lo, y_hi, taper)
    y0 = np.asarray(y0, float); ly = np.asarray(ly, float)
    out = np.empty_like(y0)
    small = np.abs(ly) < 1e-12
    big = ~small
    out[big] = (W(y0[big] + ly[big]) - W(y0[big])) / ly[big]
    # the weight itself at a point: derivative of W (flat segments)
    yy = y0[small]
    e = 1e-7
    out[small] = (W(yy + e) - W(yy - e)) / (2 * e)
    return out, (y_hi - y_lo) - taper


def _frame(ds):
    if "y_surface" in ds.attrs:
        return float(ds.attrs["y_surface"])
    ys, _ = surface_and_base(ds["x"].values, ds["y"].values, ds["radius"].values,
                             ds["fixed"].values, ds.attrs["L"])
    return ys


def stiffness_voigt_sim(ds, *, window=WINDOW, margin=MARGIN, band=None, eps=None, reg=None,
                        return_details=False):
    """``(C_sim, info)``: the 3x3 stiffness in the simulation frame, Voigt order
    ``(xx, yy, xy)`` with engineering shear, tension positive, units of stress (<m> g / <d>),
    and a dict of diagnostics (module docstring)."""
    from ..response.linear import LinearResponse   # read-only use of the response's K
    from ..config import QUASI_SLIDING_EPS
    validate_layer(ds)
    if ds.attrs["outcome"] != "static":
        raise ValueError(f"layer outcome is {ds.attrs['outcome']!r}: no elastic tensor of a "
                         "layer that is not static")
    w0, w1 = (float(v) for v in window)
    if not 0.0 <= w0 < w1 <= 1.0:
        raise ValueError(f"window must satisfy 0 <= window[0] < window[1] <= 1 (fractions of h), "
                         f"got {window}")
    h = float(ds.attrs["h"]); L = float(ds.attrs["L"])
    if band is None:
        n_lo, n_hi = w0 * h + margin, w1 * h - margin
    else:
        n_lo, n_hi = (float(v) * h for v in band)
        if not w0 <= band[0] < band[1] <= w1:
            raise ValueError(f"band {band} must lie inside the window {window} (fractions of h)")
    if not (margin >= 0 and n_hi - n_lo >= 1.0):
        raise ValueError(f"measurement band [{n_lo:.2f}, {n_hi:.2f}] <d> (window {window} of "
                         f"h = {h:.2f}, margin {margin}, band {band}) must be at least 1 <d> thick")
    kw = {}
    if eps is not None:
        kw["eps"] = eps
    if reg is not None:
        kw["reg"] = reg
    lr = LinearResponse(ds, **kw)
    ys = _frame(ds)
    C = lr.n_static
    ci, cj = lr.ci[:C], lr.cj[:C]
    N = lr.x.size
    lx = lr.x[cj] - lr.x[ci]
    lx -= L * np.rint(lx / L)
    ly = lr.y[cj] - lr.y[ci]
    st = lr.state0
    Kl = lr.local_stiffness(np.arange(C), st.active, st.sliding, st.sign, st.rolling,
                            st.rsign)    # (C, 6, 6)
    kept = (lr.dof >= 0)
    depth = ys - lr.y
    inside = kept & (depth >= w0 * h) & (depth <= w1 * h)
    # free dofs: translations inside the window, rotations of every kept mobile grain
    free = np.zeros((N, 3), bool)
    free[inside, 0:2] = True
    free[kept, 2] = True
    fidx = np.full(3 * N, -1, np.int64)
    fidx[free.ravel()] = np.arange(int(free.sum()))
    nf = int(free.sum())
    loc = np.column_stack([3 * ci, 3 * ci + 1, 3 * ci + 2, 3 * cj, 3 * cj + 1, 3 * cj + 2])
    floc = fidx[loc]                                              # (C, 6), -1: prescribed
    # assemble K_ff
    rows = np.broadcast_to(floc[:, :, None], Kl.shape).ravel()
    cols = np.broadcast_to(floc[:, None, :], Kl.shape).ravel()
    ok = (rows >= 0) & (cols >= 0)
    Kff = sp.coo_matrix((Kl.ravel()[ok], (rows[ok], cols[ok])), shape=(nf, nf)).tocsc()
    D = np.empty((N, 3))
    D[:, 0:2] = lr.kn
    D[:, 2] = lr.kn * lr.R ** 2
    reg_v = lr.reg * D.ravel()[free.ravel()]
    lu = spla.splu((Kff + sp.diags(reg_v)).tocsc())
    # affine parts of the three strains: q_aff (C, 6, 3)
    q_aff = np.zeros((C, 6, 3))
    for k, E in enumerate(_STRAINS):
        q_aff[:, 3, k] = E[0, 0] * lx + E[0, 1] * ly
        q_aff[:, 4, k] = E[1, 0] * lx + E[1, 1] * ly
    f_aff = np.einsum("cab,cbk->cak", Kl, q_aff)                   # (C, 6, 3)
    b = np.zeros((nf, 3))
    m = floc >= 0
    np.add.at(b, floc[m], f_aff[m])
    rhs = -b
    u = lu.solve(rhs)
    for _ in range(REFINE):
        u = u + lu.solve(rhs - Kff @ u)
    resid = float(np.linalg.norm(Kff @ u - rhs) / max(np.linalg.norm(rhs), 1e-300))
    q = q_aff.copy()
    uf = np.vstack([u, np.zeros((1, 3))])                           # index -1 -> 0
    q += uf[floc]
    dF = -np.einsum("cab,cbk->cak", Kl[:, 3:5, :], q)             # (C, 2, 3) force on j
    y_lo, y_hi = ys - n_hi, ys - n_lo
    taper = min(TAPER, 0.5 * (n_hi - n_lo))
    wgt, thick = segment_weights(lr.y[ci], ly, y_lo, y_hi, taper)
    area = L * thick
    lvec = np.stack([lx, ly], axis=1)                              # (C, 2)
    dsig = np.einsum("c,cak,cb->kab", wgt, dF, lvec) / area        # (3 strains, 2, 2)
    # compression-positive stress change -> tension-positive stiffness
    Csim = np.empty((3, 3))
    for k in range(3):
        s = -dsig[k]
        Csim[:, k] = [s[0, 0], s[1, 1], 0.5 * (s[0, 1] + s[1, 0])]
    shear_asym = float(np.max(np.abs(dsig[:, 0, 1] - dsig[:, 1, 0])) / np.abs(Csim).max())
    info = {"residual": resid, "n_free_grains": int(inside.sum()),
            "n_contacts_measured": int((wgt > 0).sum()), "band_n_lo": n_lo, "band_n_hi": n_hi,
            "shear_stress_asymmetry": shear_asym, "n_sliding": int(st.sliding[:C].sum())}
    if return_details:
        info.update(u=u, dF=dF, wgt=wgt)
    return Csim, info


def to_nt(Csim):
    """Voigt stiffness of the simulation frame ``(xx, yy, xy)`` to the analysis frame
    ``(nn, tt, tn)`` (``t = x``, ``n = -y``: the shear rows and columns change sign)."""
    P = np.array([[0, 1, 0], [1, 0, 0], [0, 0, -1]], float)   # (nn, tt, tn) from (xx, yy, xy)
    return P @ np.asarray(Csim, float) @ P.T


def layer_stiffness_nt(ds, **kw):
    """``(C_nt, info)``: the layer's stiffness in Voigt order ``(nn, tt, tn)``, engineering
    shear, tension positive (the input of :func:`incline.elastic.tensor.orthotropic_from_stiffness`)."""
    Csim, info = stiffness_voigt_sim(ds, **kw)
    return to_nt(Csim), info
