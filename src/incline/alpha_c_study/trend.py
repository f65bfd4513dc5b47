"""alpha_c against the thickness h, against the form the literature gives for the stopping
angle theta_stop(h) of a layer on a rough incline (docs/alpha_c.md, "Literature").

Pouliquen's h_stop(theta) = B <d> (tan theta_2 - tan theta) / (tan theta - tan theta_1), read
as theta_stop(h), is tan theta_stop = tan theta_1 + (tan theta_2 - tan theta_1) B <d> / (h +
B <d>): it falls with h and levels off at the plateau theta_1. For h well above B <d> (a few
<d> for glass beads) that is

    tan alpha_c = tan alpha_inf + c / h              (the *plateau* form),

two parameters, the plateau alpha_inf and the length c (<d>). Beside it, as the alternative
with no plateau,

    tan alpha_c = a - b ln h                          (the *logarithmic* form),

a fall by the same angle at each doubling of h. Both are fitted by unweighted least squares
on tan alpha_c over the thickness variants of a preparation (:mod:`.variants`: the plain ones
and those drawn hollow, whose rain is also cut into slices), with at least 3 thicknesses
(distinct N aspect: :func:`.variants.thickness_class`; h24 and h24_L2h are one thickness);
each fit's residuals, in degrees, say whether the data can tell the forms apart (they cannot
where both stay within the scans' resolution and transition widths). Angles in degrees, h in
<d>.
"""
from __future__ import annotations

import math

import numpy as np

from .variants import groups, hollow_thickness, series, thickness_class

#: the fewest thicknesses a two-parameter fit is made from
MIN_POINTS = 3


def thickness_points(ds, prep, variants=None):
    """(variants, h, alpha_c) of ``prep``'s thickness variants (or of ``variants``: a
    :func:`.variants.series`) with a finite alpha_c and h, sorted by h."""
    if variants is None:
        variants = groups(ds, prep)[1] + hollow_thickness(ds, prep)
    rows = []
    for v in variants:
        r = ds.sel(variant=v, prep=prep)
        h, a = float(r["h"]), float(r["alpha_c"])
        if math.isfinite(h) and math.isfinite(a):
            rows.append((h, a, v))
    rows.sort()
    return [v for _, _, v in rows], np.array([h for h, _, _ in rows]), np.array([a for _, a, _ in rows])


def _fit(x, t):
    """Least squares t = p0 + p1 x: (p0, p1)."""
    A = np.vstack([np.ones_like(x), x]).T
    return np.linalg.lstsq(A, t, rcond=None)[0]


def plateau_curve(alpha_inf, c, h):
    """alpha_c (deg) of the plateau form at thickness ``h`` (<d>)."""
    return np.degrees(np.arctan(math.tan(math.radians(alpha_inf)) + c / np.asarray(h, float)))


def log_curve(a, b, h):
    """alpha_c (deg) of the logarithmic form at thickness ``h`` (<d>)."""
    return np.degrees(np.arctan(a - b * np.log(np.asarray(h, float))))


def thickness_trend(ds, prep, series=None):
    """Both forms (module docstring) fitted to ``prep``'s alpha_c(h) in the AlphaCStudy
    ``ds`` (the reference's thickness series, or ``series``, one (label, variants) of
    :func:`.variants.series`): a dict with the points (variants, h, alpha_c), the series'
    ``label`` ("" for the reference's), ``alpha_inf`` (deg) and ``c`` (<d>) of the plateau
    form, ``a`` and ``b`` of the logarithmic one (and ``per_doubling``, its fall in degrees
    per doubling of h at the points' middle), each form's residuals (fitted minus measured,
    deg) and their largest magnitude; None with fewer than MIN_POINTS thicknesses."""
    label, members = series if series is not None else ("", None)
    variants, h, alpha = thickness_points(ds, prep, members)
    if len({thickness_class(ds, v) for v in variants}) < MIN_POINTS:   # distinct thicknesses
        return None
    t = np.tan(np.radians(alpha))
    p0, c = _fit(1.0 / h, t)
    a, mb = _fit(np.log(h), t)
    alpha_inf = math.degrees(math.atan(p0))
    res_p = plateau_curve(alpha_inf, c, h) - alpha
    res_l = log_curve(a, -mb, h) - alpha
    mid = math.sqrt(h[0] * h[-1])
    per_doubling = float(log_curve(a, -mb, mid) - log_curve(a, -mb, 2 * mid))
    return {"prep": prep, "label": label, "variants": variants, "h": h, "alpha_c": alpha,
            "alpha_inf": alpha_inf, "c": float(c), "plateau_residuals": res_p,
            "plateau_max": float(np.max(np.abs(res_p))),
            "a": float(a), "b": float(-mb), "per_doubling": per_doubling,
            "log_residuals": res_l, "log_max": float(np.max(np.abs(res_l)))}


def trends(ds, prep):
    """Every thickness trend of ``prep`` with MIN_POINTS thicknesses: the reference's
    series first, then those of :func:`.variants.series`."""
    found = [thickness_trend(ds, prep)] + [thickness_trend(ds, prep, s) for s in series(ds, prep)]
    return [t for t in found if t is not None]


def line(trend) -> str:
    """The trend as the one line of docs/alpha_c.md (``- trend PREP (h: ...`` for the
    reference's series, ``- trend PREP at LABEL (h: ...`` for another)."""
    pts = ", ".join(f"{h:.1f}: {a:.2f}" for h, a in zip(trend["h"], trend["alpha_c"]))
    at = f" at {trend['label']}" if trend.get("label") else ""
    return (f"- trend {trend['prep']}{at} (h: alpha_c) {pts}; plateau form: alpha_inf "
            f"{trend['alpha_inf']:.2f} deg, c {trend['c']:.3f} <d>, residuals up to "
            f"{trend['plateau_max']:.2f} deg; logarithmic form: {trend['per_doubling']:.2f} deg "
            f"per doubling of h, residuals up to {trend['log_max']:.2f} deg")
