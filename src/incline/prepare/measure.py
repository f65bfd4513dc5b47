"""Quick measures of a prepared layer: thickness, bulk packing fraction, coordination.

Bulk: the band from BULK_BOTTOM above the substrate's top to BULK_TOP below the free
surface (see incline.layer for y_base, y_surface). The detailed analysis lives in
incline.micro; these are the figures a preparation reports about itself.
"""
from __future__ import annotations

import numpy as np

from ..layer import surface_and_base

BULK_BOTTOM = 3.0  # <d>
BULK_TOP = 3.0     # <d>


def disc_area_in_strip(yc, r, ylo, yhi):
    """Area of each disc (centre height yc, radius r) lying between y = ylo and y = yhi."""
    def below(yv):  # area of the disc below the line y = yv
        u = np.clip((yv - yc) / r, -1.0, 1.0)
        return r * r * (np.arcsin(u) + u * np.sqrt(1 - u * u) + np.pi / 2)
    return below(yhi) - below(ylo)


def layer_measures(x, y, radius, fixed, L, contact_i, contact_j):
    fixed = np.asarray(fixed).astype(bool)
    ys, yb = surface_and_base(x, y, radius, fixed, L)
    h = ys - yb
    lo, hi = yb + BULK_BOTTOM, ys - BULK_TOP
    out = {"h": h, "y_surface": ys, "y_base": yb}
    if hi > lo:
        mob = ~fixed
        a = disc_area_in_strip(y[mob], radius[mob], lo, hi).sum()
        out["phi_bulk"] = float(a / (L * (hi - lo)))
        inb = mob & (y > lo) & (y < hi)
        z = np.zeros(len(x))
        np.add.at(z, contact_i, 1)
        np.add.at(z, contact_j, 1)
        out["Z_bulk"] = float(z[inb].mean()) if inb.any() else float("nan")
    else:
        out["phi_bulk"] = float("nan")
        out["Z_bulk"] = float("nan")
    mob = ~fixed
    out["phi_layer"] = float(np.sum(np.pi * radius[mob] ** 2) / (L * h)) if h > 0 else float("nan")
    return out
