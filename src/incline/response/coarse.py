"""Coarse-grained stress of contact forces (Goldhirsch-Goldenberg), in the frame (t, n).

Frame and signs (docs/conventions.md): ``t = x`` (periodic, period L), ``n = y_surface - y``
(depth, into the layer); a vector ``(v_x, v_y)`` has components ``v_t = v_x``,
``v_n = -v_y``. For a contact between grains a = ``contact_i`` and b = ``contact_j``, with
branch ``l = r_b - r_a`` (nearest periodic image) and ``f`` the force of a on b, the
stress is, compression positive,

    sigma_ab(r) = sum_contacts  f_a l_b  int_0^1 phi(r - r_a - s l) ds ,

the first index that of the force, the second that of the branch; ``sigma_{i n}`` is then
the traction transmitted across a plane of normal ``n_hat`` (it is what the sum rules
integrate). Static equilibrium of the grains gives ``d_b sigma_ab = rho g_a`` exactly for
any normalised kernel ``phi``; at rest there is no kinetic part. In the (t, n) frame
``sigma_tt = sigma_xx``, ``sigma_nn = sigma_yy``, ``sigma_tn = -sigma_xy`` and
``sigma_nt = -sigma_yx`` (because ``n_hat = -y_hat``).

Kernels, with the coarse-graining length ``w`` (``incline.config.COARSE_GRAINING_W = 6 <d>``):

* ``"gauss"`` (the full field, for pictures and profiles at interior depths): the 2D
  Gaussian of Goldhirsch & Goldenberg (Eur. Phys. J. E 9, 245, 2002) and Goldenberg et al.
  (PRL 96, 168001, 2006), the paper's reference for w::

      phi(t, n) = exp(-(t^2 + n^2) / w^2) / (pi w^2) ,

  so **w is sqrt(2) times the standard deviation** along each axis (std = w / sqrt(2)
  = 4.24 <d> for w = 6 <d>; full width at half maximum 2 sqrt(ln 2) w = 1.67 w). The
  segment integral is done in closed form (erf).
* ``"strip"`` (the bottom profiles): the same Gaussian along t, times a box of thickness
  ``b`` along n, ``phi = exp(-t^2/w^2)/(sqrt(pi) w) * [|n| < b/2] / b``; ``b = 0`` is a line
  (delta in n): the force per unit length across the line, smoothed along t. Across a line
  every contact that the line cuts counts once, with weight ``1/|l_n|``, so the t-integral
  of ``sigma_{i n}`` is the net force transmitted across the line, exactly.

Periodicity along t: every periodic image whose contribution exceeds
``exp(-CUTOFF^2)`` (about 1e-13) of the peak is summed, so any L works, even L < w.

Kernels are numba (``incline.config.NUMBA_OPTS``: cache, no fastmath) and serial.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr
from numba import njit

from ..config import COARSE_GRAINING_W, NUMBA_OPTS
from ..io import attrs

CUTOFF = 5.5          # kernels are cut at CUTOFF * w from the segment: exp(-30) ~ 1e-13
COMPONENTS = ("tt", "tn", "nt", "nn")   # sigma_ab = sum f_a l_b, a force index, b branch
KERNELS = {"gauss": 0, "strip": 1}
_SQRT_PI = math.sqrt(math.pi)


@dataclass(frozen=True)
class Contacts:
    """Contact geometry in the (t, n) frame: grain a's position ``(t, n)`` (t in [0, L)),
    the branch ``(lt, ln)`` from a to b (nearest image), and the period ``L``."""
    t: np.ndarray
    n: np.ndarray
    lt: np.ndarray
    ln: np.ndarray
    L: float

    @property
    def size(self) -> int:
        return int(self.t.shape[0])

    @classmethod
    def from_arrays(cls, x, y, contact_i, contact_j, L, y_surface) -> "Contacts":
        """Geometry of the contacts ``(contact_i, contact_j)`` of grains at ``(x, y)``."""
        x = np.asarray(x, float); y = np.asarray(y, float)
        ci = np.asarray(contact_i, np.int64); cj = np.asarray(contact_j, np.int64)
        L = float(L)
        lx = x[cj] - x[ci]
        lx = lx - L * np.rint(lx / L)
        ly = y[cj] - y[ci]
        return cls(t=np.mod(x[ci], L), n=float(y_surface) - y[ci], lt=lx, ln=-ly, L=L)

    @classmethod
    def from_layer(cls, ds, y_surface=None) -> "Contacts":
        """Geometry of a Layer dataset's contacts; depth from its ``y_surface``."""
        ys = ds.attrs["y_surface"] if y_surface is None else y_surface
        return cls.from_arrays(ds["x"].values, ds["y"].values, ds["contact_i"].values,
                               ds["contact_j"].values, ds.attrs["L"], ys)


def force_vectors(nx, ny, fn, ft):
    """Simulation-frame force ``(fx, fy)`` of i on j from its normal and tangential parts
    (Layer convention: ``f = fn (nx, ny) + ft (-ny, nx)``)."""
    nx = np.asarray(nx, float); ny = np.asarray(ny, float)
    fn = np.asarray(fn, float); ft = np.asarray(ft, float)
    return fn * nx - ft * ny, fn * ny + ft * nx


def tn_components(fx, fy):
    """(f_t, f_n) of simulation-frame vectors: ``f_t = f_x``, ``f_n = -f_y``."""
    return np.asarray(fx, float), -np.asarray(fy, float)


def dyads(contacts: Contacts, f_t, f_n) -> np.ndarray:
    """Per-contact ``f_a l_b`` in the order of COMPONENTS, shape ``(..., 4, n_contacts)``."""
    f_t = np.asarray(f_t, float); f_n = np.asarray(f_n, float)
    return np.stack([f_t * contacts.lt, f_t * contacts.ln, f_n * contacts.lt, f_n * contacts.ln],
                    axis=-2)


# --------------------------------------------------------------------------- kernels
@njit(**NUMBA_OPTS)
def _segment_weight(dt, dn, lt, ln, w, kind, b):
    """int_0^1 phi(dt - s lt, dn - s ln) ds for one image (see module docstring)."""
    if kind == 0:
        l2 = lt * lt + ln * ln
        l = math.sqrt(l2)
        pl = dt * lt + dn * ln
        s0 = pl / l2
        perp2 = dt * dt + dn * dn - pl * s0
        if perp2 < 0.0:
            perp2 = 0.0
        return (math.exp(-perp2 / (w * w)) / (2.0 * _SQRT_PI * w * l)
                * (math.erf(l * (1.0 - s0) / w) + math.erf(l * s0 / w)))
    # strip: the s interval where |dn - s ln| < b/2, inside [0, 1]
    if b == 0.0:
        if ln == 0.0:
            return 0.0
        s = dn / ln
        if s < 0.0 or s > 1.0:
            return 0.0
        z = (dt - s * lt) / w
        return math.exp(-z * z) / (_SQRT_PI * w * abs(ln))
    hb = 0.5 * b
    if ln == 0.0:
        if abs(dn) >= hb:
            return 0.0
        s1 = 0.0
        s2 = 1.0
    else:
        s1 = (dn - hb) / ln
        s2 = (dn + hb) / ln
        if s1 > s2:
            s1, s2 = s2, s1
        if s1 < 0.0:
            s1 = 0.0
        if s2 > 1.0:
            s2 = 1.0
        if s2 <= s1:
            return 0.0
    if abs(lt) * (s2 - s1) < 1e-9 * w:
        z = (dt - 0.5 * (s1 + s2) * lt) / w
        return (s2 - s1) * math.exp(-z * z) / (_SQRT_PI * w * b)
    return (math.erf((dt - s1 * lt) / w) - math.erf((dt - s2 * lt) / w)) / (2.0 * lt * b)


@njit(**NUMBA_OPTS)
def _point_contact_weight(pt, pn, ct, cn, lt, ln, L, w, kind, b):
    """Weight of one contact at one point, summed over the periodic images in t."""
    cut = CUTOFF * w
    dn = pn - cn
    lo = ln if ln < 0.0 else 0.0
    hi = ln if ln > 0.0 else 0.0
    reach_n = cut if kind == 0 else 0.5 * b
    if dn < lo - reach_n or dn > hi + reach_n:
        return 0.0
    dt0 = pt - ct
    dt0 -= L * math.floor(dt0 / L + 0.5)
    lo = lt if lt < 0.0 else 0.0
    hi = lt if lt > 0.0 else 0.0
    kmax = int((cut + abs(lt)) / L) + 1
    acc = 0.0
    for k in range(-kmax, kmax + 1):
        dt = dt0 + k * L
        if dt < lo - cut or dt > hi + cut:
            continue
        acc += _segment_weight(dt, dn, lt, ln, w, kind, b)
    return acc


@njit(**NUMBA_OPTS)
def _weights_kernel(pt, pn, ct, cn, lt, ln, L, w, kind, b, out):
    for p in range(pt.shape[0]):
        for c in range(ct.shape[0]):
            out[p, c] = _point_contact_weight(pt[p], pn[p], ct[c], cn[c], lt[c], ln[c],
                                              L, w, kind, b)


@njit(**NUMBA_OPTS)
def _field_kernel(pt, pn, ct, cn, lt, ln, dy, L, w, kind, b, out):
    """out[k, p] = sum_c weight(p, c) * dy[k, c] (dy: dyads, any leading count k)."""
    for p in range(pt.shape[0]):
        for c in range(ct.shape[0]):
            wgt = _point_contact_weight(pt[p], pn[p], ct[c], cn[c], lt[c], ln[c],
                                        L, w, kind, b)
            if wgt != 0.0:
                for k in range(dy.shape[0]):
                    out[k, p] += wgt * dy[k, c]


# --------------------------------------------------------------------------- public API
def _check(w, kernel, b):
    if not (np.isfinite(w) and w > 0):
        raise ValueError(f"coarse-graining length w must be positive, got {w}")
    if kernel not in KERNELS:
        raise ValueError(f"kernel must be one of {sorted(KERNELS)}, got {kernel!r}")
    if kernel == "strip" and not (np.isfinite(b) and b >= 0):
        raise ValueError(f"strip thickness b must be >= 0, got {b}")
    return KERNELS[kernel], float(b if kernel == "strip" else 0.0)


def weights(contacts: Contacts, t, n, *, w=COARSE_GRAINING_W, kernel="gauss", b=1.0):
    """Dense matrix ``W[p, c]`` of kernel integrals, so that ``sigma(point p) =
    sum_c W[p, c] f_a l_b``; points ``(t[p], n[p])`` (flattened). Memory P x C."""
    kind, b = _check(w, kernel, b)
    pt = np.ascontiguousarray(np.ravel(t), float)
    pn = np.ascontiguousarray(np.broadcast_to(n, np.shape(t)).ravel(), float)
    out = np.zeros((pt.size, contacts.size))
    _weights_kernel(pt, pn, contacts.t, contacts.n, contacts.lt, contacts.ln, contacts.L,
                    float(w), kind, b, out)
    return out


def stress_at(contacts: Contacts, f_t, f_n, t, n, *, w=COARSE_GRAINING_W, kernel="gauss",
              b=1.0) -> np.ndarray:
    """Coarse-grained stress at the points ``(t, n)`` (broadcast together).

    ``f_t, f_n``: the (t, n) components of the force of i on j of each contact, or of its
    change (a response), shape ``(n_contacts,)`` or ``(k, n_contacts)``.
    Returns ``(..., 4, *points_shape)`` in the order of COMPONENTS (tt, tn, nt, nn).
    Memory O(points + contacts): use this for large grids.
    """
    kind, b = _check(w, kernel, b)
    tb, nb = np.broadcast_arrays(np.asarray(t, float), np.asarray(n, float))
    dy = dyads(contacts, f_t, f_n)
    lead = dy.shape[:-2]
    dy2 = np.ascontiguousarray(dy.reshape(-1, contacts.size))
    out = np.zeros((dy2.shape[0], tb.size))
    _field_kernel(np.ascontiguousarray(tb.ravel()), np.ascontiguousarray(nb.ravel()),
                  contacts.t, contacts.n, contacts.lt, contacts.ln, dy2, contacts.L,
                  float(w), kind, b, out)
    return out.reshape(lead + (4,) + tb.shape)


def stress_grid(contacts: Contacts, f_t, f_n, t, n, *, w=COARSE_GRAINING_W, h=None,
                name="sigma", long_name="coarse-grained stress") -> xr.DataArray:
    """The full field ``sigma(component, n, t)`` on the grid ``t`` x ``n`` (units of <d>),
    as an xarray DataArray (for pictures); 2D Gaussian kernel. ``h`` only adds the
    coordinates ``t_over_h``, ``n_over_h``."""
    t = np.asarray(t, float); n = np.asarray(n, float)
    T, N = np.meshgrid(t, n)
    s = stress_at(contacts, f_t, f_n, T, N, w=w, kernel="gauss")
    if s.ndim != 3:
        raise ValueError("stress_grid takes one force set (f_t, f_n of shape (n_contacts,))")
    coords = {"component": ("component", list(COMPONENTS), attrs("1", "stress component (force index, branch index)")),
              "n": ("n", n, attrs("length", "depth below the free surface")),
              "t": ("t", t, attrs("length", "position along the slope"))}
    if h is not None:
        coords["n_over_h"] = ("n", n / h, attrs("1", "depth / h"))
        coords["t_over_h"] = ("t", t / h, attrs("1", "t / h"))
    return xr.DataArray(s, dims=("component", "n", "t"), coords=coords, name=name,
                        attrs=attrs("stress", long_name + ", compression positive",
                                    kernel="gauss", w=float(w),
                                    w_meaning="phi = exp(-r^2/w^2)/(pi w^2); std = w/sqrt(2)"))


def layer_stress(ds, t, n, *, w=COARSE_GRAINING_W, kernel="gauss", b=1.0) -> np.ndarray:
    """The static stress of a Layer dataset (its contact forces) at points ``(t, n)``."""
    c = Contacts.from_layer(ds)
    fx, fy = force_vectors(ds["nx"].values, ds["ny"].values, ds["fn"].values, ds["ft"].values)
    f_t, f_n = tn_components(fx, fy)
    return stress_at(c, f_t, f_n, t, n, w=w, kernel=kernel, b=b)
