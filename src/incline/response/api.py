"""Public entry points of the response: :func:`respond` (per-load bottom profiles of one
layer, by any method of :mod:`.methods`), :func:`response_forces` and :func:`response_field`
(the linear response to one load, for pictures)."""
from __future__ import annotations

import numpy as np

from ..config import COARSE_GRAINING_W, F0 as DEFAULT_F0, QUASI_SLIDING_EPS
from ..datasets import stamp
from ..io import attrs as _attrs
from ..layer import surface_and_base, validate_layer
from .coarse import Contacts, stress_grid
from .linear import QUASI_SLIDING_WARN, REGULARISATION, LinearSolver
from .loads import DEFAULT_N_LOADS, LOAD_DEPTH_MAX, LOAD_DEPTH_MIN, choose_load_grains
from .methods import METHODS, make_solver
from .profiles import (STRIP_B, T_OVER_H, bottom_strip, per_load_dataset, period_integrals,
                       profile_points, strip_profiles)
from .solver import ResponseOptions

__all__ = ["respond", "response_forces", "response_field", "METHODS", "QUASI_SLIDING_WARN"]


def _with_frame(ds):
    """Layer dataset with y_surface / y_base attributes (measured if absent)."""
    if "y_surface" in ds.attrs and "y_base" in ds.attrs:
        return ds
    ys, yb = surface_and_base(ds["x"].values, ds["y"].values, ds["radius"].values,
                              ds["fixed"].values, ds.attrs["L"])
    ds = ds.copy()
    ds.attrs.update(y_surface=ys, y_base=yb)
    return ds


def _profiles(fc, T, t_load, t_over_h, h, depth_n, w, b):
    """Bottom strip profiles (G, T, 3, P) (unscaled, <m> g / <d>) and period integrals
    (2, G, T) (<m> g) of the force changes ``fc`` (:class:`.solver.ForceChanges`) of G
    loads at ``t_load`` (<d>) and T angles, in the strip at depth ``depth_n`` (<d>)."""
    G = len(fc.blocks)
    sigma = np.empty((G, T, 3, np.size(t_over_h)))
    sums = np.empty((2, G, T))
    for g in range(G):
        pts = profile_points(t_load[g], t_over_h, h)
        if fc.reference is not None:
            before = strip_profiles(*fc.reference, pts, depth_n, w=w, b=b)
            sb = np.asarray(period_integrals(*fc.reference, t_load[g], depth_n, w=w, b=b))
        for m, c, f_t, f_n in fc.blocks[g]:
            s = strip_profiles(c, f_t, f_n, pts, depth_n, w=w, b=b)
            p = period_integrals(c, f_t, f_n, t_load[g], depth_n, w=w, b=b)
            if fc.reference is not None:
                s = s - before
                p = np.asarray(p) - sb
            sigma[g, m] = s
            sums[:, g, m] = p
    if fc.valid is not None:
        sigma[~fc.valid] = np.nan
        sums[:, ~fc.valid] = np.nan
    return sigma, sums


def respond(layer_ds, thetas=(0.0, -60.0, 60.0), n_loads=DEFAULT_N_LOADS, *, method="linear",
            seed=None, w=COARSE_GRAINING_W, F0=DEFAULT_F0, t_over_h=T_OVER_H, strip_b=STRIP_B,
            eps=QUASI_SLIDING_EPS, reg=REGULARISATION, load_depth_min=LOAD_DEPTH_MIN,
            load_depth_max=LOAD_DEPTH_MAX, surface_tol=None, load_grains=None, store_forces=False,
            slip_iterations=0, dynamic_baseline="relaxed", dynamic_geometry="baseline",
            **dynamic_kwargs):
    """Per-load bottom profiles of one layer (see :mod:`.profiles` for depth and kernel).

    Parameters: ``thetas`` overload angles (degrees); ``n_loads`` load points
    (:mod:`.loads`), drawn from ``seed`` (default: the layer's seed) unless ``load_grains``
    gives them, with their top ``load_depth_min`` to ``load_depth_max`` <d> below the local
    surface (or, with ``surface_tol``, the former top-layer rule); ``method`` one of
    :data:`.methods.METHODS`: ``"linear"`` (:mod:`.linear`: one solve, the infinitesimal-load
    response), ``"incremental"`` (:mod:`.incremental`: the quasi-static Coulomb path to F0;
    loads without one have NaN profiles) or ``"dynamic"`` (:mod:`.dynamic`: DEM relaxation);
    ``w`` coarse-graining length (<d>, Goldhirsch-Goldenberg convention, std = w/sqrt(2));
    ``F0`` overload (<m> g; a negative F0 reverses the force, the profiles and sums are
    still divided by F0, so a linear, reversible response gives the same numbers);
    ``t_over_h`` profile grid; ``strip_b`` strip thickness (<d>);
    ``eps`` quasi-sliding threshold; ``reg`` regularisation of the linear solve;
    ``store_forces`` keeps the per-contact force changes ``dfn``, ``dft`` (static frame;
    linear method);
    ``slip_iterations > 0`` (linear method) applies the Coulomb active-set correction of
    :meth:`.linear.LinearResponse.solve_coulomb` per load and angle (then not linear in F0);
    ``dynamic_baseline`` (``"relaxed"`` or ``"static"``), ``dynamic_geometry``
    (``"baseline"`` or ``"own"``) and further keywords (``ramp_time``, ``ramp_steps``,
    ``max_time``, ``force_tol``, ...) of the dynamic method: :mod:`.dynamic`.
    A layer whose outcome is not ``static`` gives a dataset with no load and its outcome.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if not (np.isfinite(F0) and F0 != 0):
        raise ValueError(f"F0 must be a nonzero number, got {F0}")
    validate_layer(layer_ds)
    ds = _with_frame(layer_ds)
    thetas = np.atleast_1d(np.asarray(thetas, float))
    if np.any(np.abs(thetas) > 90):
        raise ValueError(f"overload angles must lie in [-90, 90] degrees, got {thetas.tolist()}")
    seed = int(ds.attrs.get("seed", 0) if seed is None else seed)
    h = float(ds.attrs["h"]); L = float(ds.attrs["L"]); ys = float(ds.attrs["y_surface"])
    strip = bottom_strip(ds, strip_b)
    base_attrs = {
        "method": method, "outcome": str(ds.attrs["outcome"]), "h": h, "L": L,
        "depth": strip["depth"], "depth_n": strip["depth_n"], "strip_b": float(strip_b),
        "strip_y_lo": strip["y_lo"], "y_surface": ys, "y_base": float(ds.attrs["y_base"]),
        "w": float(w), "kernel": "strip",
        "w_meaning": "Gaussian exp(-t^2/w^2)/(sqrt(pi) w) along t (std w/sqrt(2)), box of "
                     "thickness strip_b along n on the base",
        "t_kernel_std_over_h": float(w / np.sqrt(2.0) / h), "w_F": float(w / np.sqrt(2.0) / h),
        "F0": float(F0), "load_seed": seed,
    }
    for k in ("prep", "alpha", "seed", "mu", "kn", "kt"):
        if k in ds.attrs:
            base_attrs[k] = ds.attrs[k]
    if ds.attrs["outcome"] != "static":
        empty = np.zeros((0, thetas.size, 3, np.size(t_over_h)))
        out = per_load_dataset(empty, t_over_h=t_over_h, thetas=thetas,
                               loads={"load_grain": np.zeros(0, np.int64), "load_t": np.zeros(0),
                                      "load_depth": np.zeros(0)},
                               info={}, attrs_=base_attrs)
        out.attrs["n_loads"] = 0
        return stamp(out, "Response")
    if load_grains is None:
        loads = choose_load_grains(ds, n_loads, seed, depth_min=load_depth_min,
                                   depth_max=load_depth_max, surface_tol=surface_tol)
        if surface_tol is None:
            base_attrs.update(load_rule="depth band", load_depth_min=float(load_depth_min),
                              load_depth_max=float(load_depth_max))
        else:
            base_attrs.update(load_rule="top layer", load_surface_tol=float(surface_tol))
    else:
        loads = np.atleast_1d(np.asarray(load_grains, np.int64))
        base_attrs["load_rule"] = "given"
    if loads.size == 0:
        raise ValueError("no eligible load grain in the layer (no grain of the top layer "
                         "with a contact path to the substrate)")
    G, T = loads.size, thetas.size
    t_load = np.mod(ds["x"].values[loads], L)
    options = ResponseOptions(eps=eps, reg=reg, slip_iterations=slip_iterations,
                              dynamic_baseline=dynamic_baseline,
                              dynamic_geometry=dynamic_geometry, relaxation=dynamic_kwargs)
    fc = make_solver(method, ds, options).point_loads(loads, thetas, F0)
    sigma, sums = _profiles(fc, T, t_load, t_over_h, h, strip["depth_n"], w, strip_b)
    info, extra = dict(fc.info), fc.attrs
    info["sum_nn"] = ("integral over one period of bottom sigma_nn dt, / F0 (expected cos theta)",
                      "1", sums[0] / F0)
    info["sum_tn"] = ("integral over one period of bottom sigma_tn dt, / F0 (expected sin theta)",
                      "1", sums[1] / F0)
    loads_info = {"load_grain": loads, "load_t": t_load,
                  "load_depth": ys - ds["y"].values[loads]}
    base_attrs.update(extra)
    base_attrs["n_loads"] = int(G)
    out = per_load_dataset(sigma * h / F0, t_over_h=t_over_h, thetas=thetas, loads=loads_info,
                           info=info, attrs_=base_attrs)
    out["method_of_load"] = ("load", np.array([method] * G, dtype=object))
    out["method_of_load"].attrs = {"long_name": "response method of the load", "units": "1"}
    if store_forces and fc.forces is not None:
        out["dfn"] = (("load", "theta", "contact"), fc.forces["dfn"],
                      _attrs("force", "change of the contact force vector along the static n"))
        out["dft"] = (("load", "theta", "contact"), fc.forces["dft"],
                      _attrs("force", "change of the contact force vector along the static t"))
    return stamp(out, "Response")


def response_forces(layer_ds, load_grain, theta, *, F0=DEFAULT_F0, eps=QUASI_SLIDING_EPS,
                    reg=REGULARISATION):
    """(f_t, f_n) per contact of the static layer (<m> g, (t, n) frame): the change of its
    force of i on j in the linear response to ``F0`` at angle ``theta`` (degrees) on
    ``load_grain`` (for pictures)."""
    ds = _with_frame(layer_ds)
    fc = LinearSolver(ds, ResponseOptions(eps=eps, reg=reg)).point_loads(
        [int(load_grain)], [float(theta)], F0)
    block = fc.blocks[0][0]
    return block.f_t[0], block.f_n[0]


def response_field(layer_ds, load_grain, theta, t=None, n=None, *, w=COARSE_GRAINING_W,
                   F0=DEFAULT_F0, **kw):
    """Full field ``sigma(component, n, t)`` (<m> g / <d>, 2D Gaussian kernel) of the linear
    response to one load; default grid: the whole period and depth at 0.5 <d> spacing."""
    ds = _with_frame(layer_ds)
    f_t, f_n = response_forces(ds, load_grain, theta, F0=F0, **kw)
    L = float(ds.attrs["L"]); hh = float(ds.attrs["h"])
    t = np.arange(0.0, L, 0.5) if t is None else t
    n = np.arange(0.0, hh + 0.25, 0.5) if n is None else n
    return stress_grid(Contacts.from_layer(ds), f_t, f_n, t, n, w=w, h=hh)
