"""Contract of the **AlphaCStudy** dataset: alpha_c, its transition, the static fraction per
angle, phi and h of each (variant, prep) of the alpha_c study (issue 19), built by
:func:`incline.alpha_c_study.collect.study_dataset`.

Checked on read: counts n_static <= n_runs (NaN where an angle was not scanned), the static
fraction in [0, 1], alpha_c in [0, 45) deg and inside [alpha_all_static, alpha_none_static]
where both are known, a width >= 0, phi in (0, 1), h > 0 (each NaN allowed: no crossing, or no
static layer)."""
from __future__ import annotations

import numpy as np

KIND = "AlphaCStudy"
VARIABLES = ("alpha_c", "transition_width", "alpha_all_static", "alpha_none_static",
             "static_fraction", "n_runs", "n_static", "phi", "phi_se", "h", "n_grains",
             "aspect", "scan_status", "options_json", "layer_alpha", "layer_outcome")
ATTRS = ("reference", "phi_angles")


def validate(ds):
    ns, nr = ds["n_static"].values, ds["n_runs"].values
    if not np.array_equal(np.isnan(ns), np.isnan(nr)) or (ns[~np.isnan(ns)] > nr[~np.isnan(nr)]).any():
        raise ValueError("AlphaCStudy: n_static must be <= n_runs where an angle was scanned")
    f = ds["static_fraction"].values
    if ((f < 0) | (f > 1)).any():
        raise ValueError("AlphaCStudy: static_fraction outside [0, 1]")

    def finite(name):
        v = ds[name].values.astype(float)
        return v, np.isfinite(v)

    ac, ok = finite("alpha_c")
    if ((ac[ok] < 0) | (ac[ok] >= 45)).any():
        raise ValueError("AlphaCStudy: alpha_c outside [0, 45) degrees")
    lo, ok_lo = finite("alpha_all_static")
    hi, ok_hi = finite("alpha_none_static")
    both = ok & ok_lo & ok_hi
    if ((ac[both] < lo[both] - 1e-9) | (ac[both] > hi[both] + 1e-9)).any():
        raise ValueError("AlphaCStudy: alpha_c outside its transition [alpha_all_static, "
                         "alpha_none_static]")
    w, okw = finite("transition_width")
    if (w[okw] < 0).any():
        raise ValueError("AlphaCStudy: negative transition_width")
    phi, okp = finite("phi")
    if ((phi[okp] <= 0) | (phi[okp] >= 1)).any():
        raise ValueError("AlphaCStudy: phi outside (0, 1)")
    h, okh = finite("h")
    if (h[okh] <= 0).any():
        raise ValueError("AlphaCStudy: h <= 0")
