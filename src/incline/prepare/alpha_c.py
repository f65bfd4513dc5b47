"""The unjamming angle alpha_c from the outcomes of many preparations.

For each preparation and angle, the fraction f(alpha) of seeds that reached a static layer.
alpha_c is where f falls below one half, found by linear interpolation between the last
angle with f >= 1/2 and the first angle above it with f < 1/2; the transition width is
the distance between the last angle where every seed stopped (f = 1) and the first angle
where none did (f = 0) (NaN when either is not bracketed by the scan).
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..datasets import stamp
from ..io import attrs, read_netcdf


def static_fraction(outcomes):
    """outcomes: iterable of (prep, alpha, seed, outcome) -> Dataset of counts and fraction."""
    rows = list(outcomes)
    preps = sorted({r[0] for r in rows})
    alphas = sorted({float(r[1]) for r in rows})
    n_static = np.zeros((len(preps), len(alphas)))
    n_total = np.zeros_like(n_static)
    for prep, alpha, _seed, outcome in rows:
        i, j = preps.index(prep), alphas.index(float(alpha))
        n_total[i, j] += 1
        n_static[i, j] += outcome == "static"
    with np.errstate(invalid="ignore", divide="ignore"):
        frac = np.where(n_total > 0, n_static / np.maximum(n_total, 1), np.nan)
    ds = xr.Dataset(
        {"n_static": (("prep", "alpha"), n_static, attrs("1", "layers that reached static equilibrium")),
         "n_runs": (("prep", "alpha"), n_total, attrs("1", "layers prepared")),
         "static_fraction": (("prep", "alpha"), frac, attrs("1", "fraction of seeds reaching a static layer"))},
        coords={"prep": ("prep", preps), "alpha": ("alpha", alphas, attrs("degree", "substrate tilt angle"))})
    ac = np.full(len(preps), np.nan)
    width = np.full(len(preps), np.nan)
    for i in range(len(preps)):
        ac[i], width[i] = critical_angle(np.array(alphas), frac[i])
    ds["alpha_c"] = ("prep", ac, attrs("degree", "unjamming angle: static fraction falls below 1/2"))
    ds["transition_width"] = ("prep", width, attrs("degree", "width of the partial-convergence range"))
    return stamp(ds, "AlphaC")


def critical_angle(alphas, frac):
    """(alpha_c, width) from f(alpha); see the module docstring."""
    ok = np.isfinite(frac)
    a, f = alphas[ok], frac[ok]
    ac = np.nan
    for k in range(len(a) - 1):
        if f[k] >= 0.5 and f[k + 1] < 0.5:
            ac = a[k] + (f[k] - 0.5) / (f[k] - f[k + 1]) * (a[k + 1] - a[k])
            break
    width = np.nan
    full = np.flatnonzero(f >= 1.0)
    none = np.flatnonzero(f <= 0.0)
    if full.size and none.size:
        last_full = a[full].max()
        above = a[none][a[none] > last_full]
        if above.size:
            width = above.min() - last_full
    return ac, width


def scan_from_files(paths):
    rows = []
    for p in paths:
        ds = read_netcdf(p)
        rows.append((ds.attrs["prep"], ds.attrs["alpha"], ds.attrs["seed"], ds.attrs["outcome"]))
    return static_fraction(rows)
