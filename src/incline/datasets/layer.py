"""Contract of the **Layer** dataset (built by :func:`incline.layer.make_layer_dataset`).

Checked on every read: finite grain and contact arrays, radii and masses > 0, contact
indices in range and no self-contact, unit normals (within :data:`NORMAL_TOL`), ``fn >= 0``,
``|ft| <= mu fn (1 + tol)`` with ``tol`` the static criterion's force tolerance, and, for a
``static`` layer, every mobile grain balanced under gravity ``g (sin alpha, -cos alpha)``
(simulation frame, g = 1): unbalanced force below ``force_tol`` times its weight and
unbalanced torque below ``force_tol`` times its weight times its radius, with
``force_tol`` the layer's own static criterion (attribute ``prep_force_tol``, else
:data:`incline.config.STATIC_FORCE_TOL`). Forces in <m> g, lengths in <d>.
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from .. import config as C
from ..contact_law import beyond_cone
from ..parameters import PARAMETERS

KIND = "Layer"
VARIABLES = ("x", "y", "radius", "mass", "fixed", "contact_i", "contact_j", "nx", "ny", "fn", "ft")
ATTRS = ("alpha", "mu", "kn", "kt", "L", "outcome", "h")
NORMAL_TOL = 1e-6   # | |n|^2 - 1 | allowed (the DEM writes them to ~1e-15)


def grain_imbalance(ds: xr.Dataset):
    """(|F| / (m g), |T| / (m g r)) of every grain: the net force of gravity and the contact
    forces, and the net torque of the contact forces (and rolling moments ``mr`` where the
    layer has them), over its weight (and radius)."""
    n = ds.sizes["grain"]
    ci = ds["contact_i"].values.astype(np.int64); cj = ds["contact_j"].values.astype(np.int64)
    nx = ds["nx"].values; ny = ds["ny"].values; fn = ds["fn"].values; ft = ds["ft"].values
    r = ds["radius"].values.astype(float); m = ds["mass"].values.astype(float)
    a = np.radians(float(ds.attrs["alpha"]))
    Fx = fn * nx - ft * ny            # force of i on j
    Fy = fn * ny + ft * nx
    fx = m * np.sin(a); fy = -m * np.cos(a); tq = np.zeros(n)
    np.add.at(fx, cj, Fx); np.add.at(fy, cj, Fy)
    np.add.at(fx, ci, -Fx); np.add.at(fy, ci, -Fy)
    np.add.at(tq, cj, -r[cj] * ft); np.add.at(tq, ci, -r[ci] * ft)
    if "mr" in ds:                    # rolling moments (rolling resistance): +mr on j, -mr on i
        mr = ds["mr"].values
        np.add.at(tq, cj, mr); np.add.at(tq, ci, -mr)
    return np.hypot(fx, fy) / m, np.abs(tq) / (m * r)


def validate(ds: xr.Dataset, require_static: bool = False, balance: bool = True) -> None:
    """Raise ValueError naming the first broken rule of the module docstring;
    ``require_static``: refuse a layer whose outcome is not ``static``; ``balance``: check
    the per-grain balance of a static layer."""
    outcome = str(ds.attrs["outcome"])
    if require_static and outcome != "static":
        raise ValueError(f"layer outcome is {outcome!r}, not 'static': a flowing layer "
                         "has no static contact network to analyse")
    for name in ("alpha", "mu", "kn", "kt", "L", "h"):
        v = float(ds.attrs[name])
        if not np.isfinite(v):
            raise ValueError(f"attribute {name} = {v} is not finite")
    PARAMETERS["mu"].check(float(ds.attrs["mu"]), "layer attribute mu")
    for name in VARIABLES:
        v = ds[name].values
        if v.dtype.kind == "f" and not np.all(np.isfinite(v)):
            bad = int(np.count_nonzero(~np.isfinite(v)))
            raise ValueError(f"{name} has {bad} non-finite value(s) (NaN or inf)")
    if not (np.all(ds["radius"].values > 0) and np.all(ds["mass"].values > 0)):
        raise ValueError("radius and mass must be > 0 for every grain")
    n = ds.sizes["grain"]
    ci = ds["contact_i"].values; cj = ds["contact_j"].values
    if ci.size:
        if ci.dtype.kind not in "iu" or cj.dtype.kind not in "iu":
            raise ValueError("contact_i and contact_j must be integer grain indices")
        if min(ci.min(), cj.min()) < 0 or max(ci.max(), cj.max()) >= n:
            raise ValueError(f"contact indices out of range of the {n} grains")
        if np.any(ci == cj):
            raise ValueError(f"contact {int(np.argmax(ci == cj))} joins a grain to itself")
    nn = ds["nx"].values ** 2 + ds["ny"].values ** 2
    if np.any(np.abs(nn - 1.0) > NORMAL_TOL):
        k = int(np.argmax(np.abs(nn - 1.0)))
        raise ValueError(f"contact {k}: normal (nx, ny) is not a unit vector (length "
                         f"{np.sqrt(nn[k]):.9g}; allowed within {NORMAL_TOL:g} of 1)")
    fn = ds["fn"].values; ft = ds["ft"].values
    if np.any(fn < 0):
        k = int(np.argmin(fn))
        raise ValueError(f"contact {k}: fn = {fn[k]:.6g} < 0 (contacts only push)")
    tol = C.STATIC_FORCE_TOL
    over = beyond_cone(fn, ft, float(ds.attrs["mu"]), tol)
    if np.any(over):
        k = int(np.flatnonzero(over)[0])
        raise ValueError(f"{int(over.sum())} contact(s) with |ft| > mu fn (1 + {tol:g}) "
                         f"(first: contact {k}, fn = {fn[k]:.6g}, ft = {ft[k]:.6g})")
    if balance and outcome == "static":
        force_tol = float(ds.attrs.get("prep_force_tol", C.STATIC_FORCE_TOL))
        f, t = grain_imbalance(ds)
        mob = ds["fixed"].values == 0
        for what, v in (("force / weight", f), ("torque / (weight radius)", t)):
            worst = np.where(mob, v, 0.0)
            if np.any(worst >= force_tol):
                g = int(np.argmax(worst))
                raise ValueError(f"static layer out of balance: grain {g} has unbalanced {what} "
                                 f"= {worst[g]:.3g}, the static criterion allows < {force_tol:g}")
