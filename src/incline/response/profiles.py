"""Bottom stress profiles of a response, their sum rules, and the ensemble reduction.

Where the bottom profiles are taken. The substrate grains are held by the walls, so the
contact stress vanishes below their centres; a kernel of width w straddling the base
(n = h) would see only part of the load. All three components ``nn``, ``tn``, ``tt`` are
therefore taken in one strip of thickness ``b`` (default ``STRIP_B = 1 <d>``) lying on the
base, ``y_base <= y <= y_base + b`` (``y_base``: the mean top of the substrate grains, as in
:func:`incline.layer.surface_and_base`; raised to the highest substrate centre if that
is higher), with the Gaussian of coarse-graining length w along t (kernel ``"strip"`` of
:mod:`.coarse`). The profiles are those at depth

    n_b = y_surface - y_base - b/2 = h - b/2,   i.e.  depth = n_b / h = 1 - b / (2 h)

(about 0.978 for h = 23 <d>): the ``depth`` attribute, to be passed as is to the elastic
comparison (``incline.elastic.response_profiles(..., depth=depth)``), together with the
smoothing along t: a Gaussian of standard deviation ``w / sqrt(2)`` (attributes
``t_kernel_std_over_h`` and ``w_F``, units of h: the ``w_F`` of the elastic model, whose
load spectrum ``exp(-w_F^2 q^2 / 2)`` is that of a Gaussian of standard deviation w_F). Every line inside the strip lies between the
substrate centres and the load, so the t-integral of ``sigma_nn`` over one period is the
force transmitted to the substrate, ``F0 cos(theta)`` at equilibrium, and that of
``sigma_tn`` is ``F0 sin(theta)``, exactly for the linear response.

Profiles are ``sigma_ij h / F0`` against ``t / h``, ``t`` measured from the load grain's
centre along +t (downhill) and taken across the periodic boundary: the grid point
``tau`` is the point ``t_load + tau h`` of the periodic layer (a grid wider than L
repeats points). Default grid: 121 points on [-3, 3].
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..datasets import stamp
from ..io import attrs
from .coarse import COMPONENTS, Contacts, dyads, weights

STRIP_B = 1.0                              # <d>
T_OVER_H = np.linspace(-3.0, 3.0, 121)
PROFILE_COMPONENTS = ("nn", "tn", "tt")
_IDX = [COMPONENTS.index(c) for c in PROFILE_COMPONENTS]


def bottom_strip(ds, b=STRIP_B) -> dict:
    """The strip of the bottom profiles of a Layer dataset: ``y_lo``, ``y_hi``, depth of its
    centre ``depth_n`` (<d>) and ``depth`` (units of h)."""
    if not b >= 0:
        raise ValueError(f"strip thickness must be >= 0, got {b}")
    fixed = ds["fixed"].values.astype(bool)
    y_lo = float(ds.attrs["y_base"])
    if fixed.any():
        y_lo = max(y_lo, float(ds["y"].values[fixed].max()))
    ys = float(ds.attrs["y_surface"]); h = float(ds.attrs["h"])
    depth_n = ys - (y_lo + 0.5 * b)
    return {"y_lo": y_lo, "y_hi": y_lo + b, "depth_n": depth_n, "depth": depth_n / h, "b": float(b)}


def profile_points(t_load, t_over_h, h):
    """Points ``t`` (<d>) of the profile grid of a load at ``t_load``."""
    return float(t_load) + np.asarray(t_over_h, float) * float(h)


def strip_profiles(contacts: Contacts, f_t, f_n, t_points, depth_n, *, w, b, W=None):
    """Bottom profiles ``(..., 3, P)`` (nn, tn, tt; unscaled) of forces ``(..., C)``.
    ``W``: precomputed :func:`.coarse.weights` at these points (reused over thetas)."""
    if W is None:
        W = weights(contacts, t_points, depth_n, w=w, kernel="strip", b=b)
    dy = dyads(contacts, f_t, f_n)[..., _IDX, :]
    lead = dy.shape[:-1]
    return (dy.reshape(-1, dy.shape[-1]) @ W.T).reshape(lead + (W.shape[0],))


def period_integrals(contacts: Contacts, f_t, f_n, t0, depth_n, *, w, b):
    """``(int sigma_nn dt, int sigma_tn dt)`` over one period of the strip profile, by the
    periodic trapezoid rule on a grid of spacing <= w/4 (the integrand is a sum of Gaussians
    of standard deviation w/sqrt(2): the rule is exact to ~1e-15)."""
    M = int(np.ceil(4.0 * contacts.L / w)) + 1
    tp = float(t0) + np.arange(M) * contacts.L / M
    s = strip_profiles(contacts, f_t, f_n, tp, depth_n, w=w, b=b)
    tot = s.sum(axis=-1) * contacts.L / M
    return tot[..., 0], tot[..., 1]


def per_load_dataset(sigma, *, t_over_h, thetas, loads, info, attrs_):
    """The per-load profile dataset of one layer.

    ``sigma``: (load, theta, component, t) already scaled by h / F0. ``loads``: dict of
    per-load arrays (``load_grain``, ``load_t``, ``load_depth``); ``info``: dict of
    (load, theta) arrays; ``attrs_``: global attributes.
    """
    nl = np.asarray(sigma).shape[0]
    coords = {
        "load": ("load", np.arange(nl), attrs("1", "load-point index within the layer")),
        "theta": ("theta", np.asarray(thetas, float),
                  attrs("degree", "overload angle from +n, positive downhill")),
        "component": ("component", list(PROFILE_COMPONENTS), attrs("1", "stress component sigma_ij, i force, j branch (t, n frame)")),
        "t": ("t", np.asarray(t_over_h, float), attrs("1", "t / h, from the load point, across the periodic boundary")),
    }
    data = {"sigma": (("load", "theta", "component", "t"), np.asarray(sigma, float),
                      attrs("1", "bottom stress response sigma_ij h / F0 (compression positive)"))}
    meta = {
        "load_grain": ("grain index of the load", "1"),
        "load_t": ("position t of the load grain", "length"),
        "load_depth": ("depth n of the load grain centre", "length"),
    }
    for k, v in loads.items():
        long, u = meta[k]
        data[k] = ("load", np.asarray(v), attrs(u, long))
    for k, (long, u, v) in info.items():
        data[k] = (("load", "theta"), np.asarray(v), attrs(u, long))
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update(attrs_)
    return ds


def _check_same(dsets, names):
    ref = dsets[0]
    for d in dsets[1:]:
        for c in names:
            if c in ("theta", "t", "component"):
                a, b = ref[c].values, d[c].values
                same = a.shape == b.shape and (np.array_equal(a, b) if a.dtype.kind in "OUS"
                                               else np.allclose(a, b, rtol=0, atol=1e-12))
            else:
                a, b = ref.attrs.get(c), d.attrs.get(c)
                same = (a == b) if not isinstance(a, float) else np.isclose(a, b)
            if not same:
                raise ValueError(f"response files disagree on {c!r}: {a!r} vs {b!r}; "
                                 "profiles can only average responses of one (prep, alpha) "
                                 "taken the same way")


def reduce_profiles(dsets) -> xr.Dataset:
    """The **Profiles** dataset of docs/conventions.md from per-load datasets of many layers.

    Layers whose outcome is not ``static`` (or without loads) are left out and counted.
    ``sigma`` is the mean of ``sigma_ij h / F0`` over all loads of all static layers,
    ``sigma_std`` the sample standard deviation (ddof = 1) over the same loads,
    ``sigma_sem`` = sigma_std / sqrt(n_loads_used). Loads whose profile at a theta is NaN
    (method ``incremental``: no quasi-static path to F0 there) are left out at that theta:
    ``n_loads_used`` (theta) counts the loads averaged, attribute ``n_loads_excluded`` the
    (load, theta) pairs left out; a theta with no load left has NaN profiles, one with a
    single load a NaN standard deviation (the elastic fit leaves out angles with fewer than
    2 loads). ``h`` is the mean thickness of the layers
    (each layer is scaled by its own h), ``depth`` the mean of their depths (units of h),
    ``load_depth`` the mean depth of the load grains' centres below the surface (<d>) and
    ``load_depth_over_h`` the mean of that over each layer's h. ``sigma_load`` (load, theta,
    component, t) keeps every load's profiles and ``layer_of_load`` its layer (0 ..
    n_layers - 1, in the order of the layers' first files): the independent samples that
    the fit's bootstrap resamples.
    """
    dsets = list(dsets)
    if not dsets:
        raise ValueError("no response dataset given")
    use = [d for d in dsets if d.attrs.get("outcome") == "static" and d.sizes.get("load", 0) > 0]
    # a layer may come in several files (load batches): count layers, not files
    key = lambda k, d: (d.attrs.get("prep"), d.attrs.get("alpha"), d.attrs.get("seed", f"file{k}"),
                        d.attrs.get("y_surface"))
    keys = [key(k, d) for k, d in enumerate(dsets)]
    flow = {kk for kk, d in zip(keys, dsets) if d.attrs.get("outcome") != "static"}
    used = {kk for kk, d in zip(keys, dsets) if d.attrs.get("outcome") == "static" and d.sizes.get("load", 0) > 0}
    empty = {kk for kk, d in zip(keys, dsets) if d.attrs.get("outcome") == "static"} - used
    n_flow, n_empty = len(flow), len(empty)
    if not use:
        raise ValueError(f"none of the {len(dsets)} response files has a static layer with "
                         f"loads ({n_flow} flowing): no profile to average")
    _check_same(use, ["theta", "t", "component", "method", "w", "strip_b", "kernel", "prep", "alpha", "F0"])
    s = np.concatenate([d["sigma"].values for d in use], axis=0)
    nl = s.shape[0]
    ok = np.isfinite(s).all(axis=(2, 3))                 # (load, theta)
    n_used = ok.sum(axis=0)
    if ok.all():
        mean = s.mean(axis=0)
        std = s.std(axis=0, ddof=1) if nl > 1 else np.full_like(mean, np.nan)
    else:   # incremental loads with no quasi-static path to F0 (NaN profiles) left out
        if (n_used == 0).all():
            raise ValueError("no load with a finite profile at any theta: no profile to average")
        mean = np.full(s.shape[1:], np.nan)
        std = np.full(s.shape[1:], np.nan)
        for m in range(s.shape[1]):
            sm = s[ok[:, m], m]
            if sm.shape[0]:
                mean[m] = sm.mean(axis=0)
            if sm.shape[0] > 1:
                std[m] = sm.std(axis=0, ddof=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        sem = std / np.sqrt(n_used)[:, None, None]
    ids = {id(d) for d in use}
    per_layer = {kk: d for kk, d in zip(keys, dsets) if id(d) in ids}
    hs = np.array([d.attrs["h"] for d in per_layer.values()])
    deps = np.array([d.attrs["depth"] for d in per_layer.values()])
    loads_seen = [(kk, int(g)) for kk, d in zip(keys, dsets) if id(d) in ids for g in d["load_grain"].values]
    if len(set(loads_seen)) != len(loads_seen):
        raise ValueError("the same load grain of the same layer appears in two response files")
    ld = np.concatenate([d["load_depth"].values for d in use])
    ldh = np.concatenate([d["load_depth"].values / d.attrs["h"] for d in use])
    ref = use[0]
    coords = {c: ref[c] for c in ("theta", "component", "t")}
    # per-load profiles and the layer of each load, for the fit's bootstrap
    layer_ids = {kk: i for i, kk in enumerate(per_layer)}
    layer_of = np.concatenate([np.full(d.sizes["load"], layer_ids[kk], np.int64)
                               for kk, d in zip(keys, dsets) if id(d) in ids])
    out = xr.Dataset({
        "sigma": (("theta", "component", "t"), mean,
                  attrs("1", "mean bottom stress response sigma_ij h / F0 over loads",
                        ancillary_variables="sigma_std sigma_sem")),
        "sigma_std": (("theta", "component", "t"), std,
                      attrs("1", "standard deviation over loads of sigma_ij h / F0 (ddof=1)")),
        "sigma_sem": (("theta", "component", "t"), sem,
                      attrs("1", "standard error of the mean of sigma_ij h / F0")),
        "n_loads_used": (("theta",), n_used.astype(np.int64),
                         attrs("1", "loads averaged at each theta (all, but for incremental "
                               "loads with no quasi-static path to F0)")),
        "sigma_load": (("load", "theta", "component", "t"), s,
                       attrs("1", "bottom stress response sigma_ij h / F0 of each load (NaN: "
                             "no quasi-static path at that theta)")),
        "layer_of_load": (("load",), layer_of,
                          attrs("1", "index of the layer of each load (0 .. n_layers - 1)")),
    }, coords=coords)
    out.attrs.update({
        "h": float(hs.mean()), "h_min": float(hs.min()), "h_max": float(hs.max()),
        "depth": float(deps.mean()), "depth_min": float(deps.min()), "depth_max": float(deps.max()),
        "n_loads": int(nl), "n_loads_excluded": int((~ok).sum()), "n_layers": len(used), "n_files": len(use), "n_layers_flowing": int(n_flow),
        "n_layers_without_loads": int(n_empty),
        "load_depth": float(ld.mean()), "load_depth_over_h": float(ldh.mean()),
        "layer_seeds": sorted({int(d.attrs.get("seed", -1)) for d in use}),
    })
    for k in ("prep", "alpha", "method", "w", "w_meaning", "kernel", "strip_b", "F0", "load_rule",
              "load_depth_min", "load_depth_max", "load_surface_tol"):
        if k in ref.attrs:
            out.attrs[k] = ref.attrs[k]
    for k in ("t_kernel_std_over_h", "w_F", "L"):
        if all(k in d.attrs for d in use):
            out.attrs[k] = float(np.mean([d.attrs[k] for d in use]))
    return stamp(out, "Profiles")
