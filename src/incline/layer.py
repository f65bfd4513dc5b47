"""The **Layer** dataset of docs/conventions.md: a static (or flowing) layer and its contacts.

Simulation frame: x along the substrate, downhill, periodic with period L; y up, normal to
the substrate. Per grain: ``x``, ``y``, ``radius``, ``mass``, ``fixed`` (1 = substrate).
Per contact: ``contact_i``, ``contact_j``, unit normal ``nx``, ``ny`` from i towards j
(nearest periodic image), ``fn``, ``ft``: the force exerted by i on j is
``fn * (nx, ny) + ft * (-ny, nx)``; its torque on either grain is ``-radius * ft``.

Thickness (:func:`surface_and_base`): the base is the mean top ``y + r`` of the substrate
grains; the free surface is the mean, over bins of width ``2 <d>`` along x, of the highest
``y + r`` of a mobile grain in the bin. ``h = y_surface - y_base``; depth ``n = y_surface - y``.
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from .datasets import check, stamp
from .io import attrs

SURFACE_BIN = 2.0  # <d>, width of the bins that define the free surface


def surface_and_base(x, y, radius, fixed, L, bin_width=SURFACE_BIN):
    """(y_surface, y_base) in the simulation frame, units of <d> (see module docstring)."""
    x = np.asarray(x, float); y = np.asarray(y, float); r = np.asarray(radius, float)
    fixed = np.asarray(fixed).astype(bool)
    y_base = float(np.mean(y[fixed] + r[fixed])) if fixed.any() else 0.0
    mob = ~fixed
    if not mob.any():
        return y_base, y_base
    nb = max(1, int(L // bin_width))
    b = np.floor(np.mod(x[mob], L) / (L / nb)).astype(int) % nb
    top = np.full(nb, -np.inf)
    np.maximum.at(top, b, y[mob] + r[mob])
    top = top[np.isfinite(top)]
    return float(top.mean()), y_base


def make_layer_dataset(x, y, radius, mass, fixed, contact_i, contact_j, nx, ny, fn, ft,
                       *, alpha, mu, kn, kt, L, dt, seed, prep, outcome, h=None,
                       extra_vars=None, **extra_attrs) -> xr.Dataset:
    """Build a Layer dataset with CF attributes. ``h`` is measured if not given."""
    fixed = np.asarray(fixed, dtype=np.int8)
    if h is None:
        ys, yb = surface_and_base(x, y, radius, fixed, L)
        h = ys - yb
    else:
        ys, yb = surface_and_base(x, y, radius, fixed, L)
    data = {
        "x": ("grain", np.asarray(x, float), attrs("length", "position along the slope (downhill)")),
        "y": ("grain", np.asarray(y, float), attrs("length", "height normal to the substrate")),
        "radius": ("grain", np.asarray(radius, float), attrs("length", "grain radius")),
        "mass": ("grain", np.asarray(mass, float), attrs("mass", "grain mass")),
        "fixed": ("grain", fixed, attrs("1", "1 for fixed substrate grains")),
        "contact_i": ("contact", np.asarray(contact_i, np.int64), attrs("1", "first grain of the contact")),
        "contact_j": ("contact", np.asarray(contact_j, np.int64), attrs("1", "second grain of the contact")),
        "nx": ("contact", np.asarray(nx, float), attrs("1", "unit normal from i to j, x component")),
        "ny": ("contact", np.asarray(ny, float), attrs("1", "unit normal from i to j, y component")),
        "fn": ("contact", np.asarray(fn, float), attrs("force", "normal force of i on j (repulsive > 0)")),
        "ft": ("contact", np.asarray(ft, float), attrs("force", "tangential force of i on j along (-ny, nx)")),
    }
    for k, v in (extra_vars or {}).items():
        data[k] = v
    ds = xr.Dataset(data)
    ds.attrs.update(dict(alpha=float(alpha), mu=float(mu), kn=float(kn), kt=float(kt), L=float(L),
                         dt=float(dt), seed=int(seed), prep=str(prep), outcome=str(outcome),
                         h=float(h), y_surface=float(ys), y_base=float(yb)))
    ds.attrs.update(extra_attrs)
    return stamp(ds, "Layer")


def validate_layer(ds: xr.Dataset, require_static: bool = False) -> None:
    """Raise ValueError naming what is missing or wrong in a Layer dataset: the checks of
    :mod:`incline.datasets.layer` except the per-grain balance (which files read by
    ``incline`` also pass; hand-built test packings need not)."""
    check(ds, "Layer", source="layer dataset", require_static=require_static, balance=False)
