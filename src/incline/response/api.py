"""Public entry points of the response: :func:`respond` (per-load bottom profiles of one
layer) and :func:`response_field` (the full field of one load, for pictures).

Contract of the dynamic relaxation (``incline.response.dynamic``, written with the DEM)::

    respond_dynamic(layer_ds, load_grains, thetas, F0, **kwargs) -> result
        (load_grains: grain indices; thetas: degrees; the force on load_grains[k] is
         F0 (sin theta, -cos theta) in the simulation frame, applied at its centre)

``result[k][m]`` is the relaxed state for ``load_grains[k]`` and ``thetas[m]``: a mapping
(or Layer-like xr.Dataset) with either

* ``x``, ``y`` (grain positions after) and ``contact_i``, ``contact_j``, ``nx``, ``ny``,
  ``fn``, ``ft`` (the contacts after, Layer meaning): the response is the change of every
  contact force (after minus before; a contact present in one state only counts as zero
  force in the other) coarse-grained on the baseline's geometry (``dynamic_geometry=
  "baseline"``, default), or the coarse-grained stress after minus before, each with its
  own geometry (``"own"``); or
* ``dfn``, ``dft`` per contact of the static layer: the change of the force vector of i on
  j projected on the static frame (n, t), as the linear solver gives it;

and optionally ``diagnostics``, a mapping of numbers (``n_opened``, ``n_closed``,
``n_slid``, ``steps``, ...), reported per (load, theta) where present.
"""
from __future__ import annotations

import importlib
import logging

import numpy as np

from ..config import COARSE_GRAINING_W, F0 as DEFAULT_F0, QUASI_SLIDING_EPS
from ..layer import surface_and_base, validate_layer
from .coarse import Contacts, force_vectors, stress_grid, tn_components
from .incremental import NEAR_GAP
from .linear import REGULARISATION, LinearResponse
from .loads import DEFAULT_N_LOADS, LOAD_DEPTH_MAX, LOAD_DEPTH_MIN, choose_load_grains
from .profiles import (STRIP_B, T_OVER_H, bottom_strip, per_load_dataset, period_integrals,
                       profile_points, strip_profiles)

log = logging.getLogger(__name__)

QUASI_SLIDING_WARN = 0.01
"""Fraction of quasi-sliding contacts above which the linear method warns. Measured
(N = 900, docs/response.md): the layers on which it agrees with the DEM have 0-0.11 %; the
GG layer near alpha_c on which it does not, 4.4 %."""

METHODS = ("linear", "incremental", "dynamic")
DYNAMIC_COUNTS = ("n_opened", "n_closed", "n_slid", "steps", "static")


def _dynamic_module():
    try:
        return importlib.import_module("incline.response.dynamic")
    except ModuleNotFoundError as exc:
        if exc.name not in ("incline.response.dynamic",):
            raise
        raise NotImplementedError(
            "method='dynamic' needs incline.response.dynamic.respond_dynamic (the DEM "
            "relaxation), which is not installed in this tree; use method='linear'") from exc


def _with_frame(ds):
    """Layer dataset with y_surface / y_base attributes (measured if absent)."""
    if "y_surface" in ds.attrs and "y_base" in ds.attrs:
        return ds
    ys, yb = surface_and_base(ds["x"].values, ds["y"].values, ds["radius"].values,
                              ds["fixed"].values, ds.attrs["L"])
    ds = ds.copy()
    ds.attrs.update(y_surface=ys, y_base=yb)
    return ds


def _linear_forces(ds, loads, thetas, F0, eps, reg, slip_iterations=0, incremental=False):
    lr = LinearResponse(ds, eps=eps, reg=reg, near_gap=NEAR_GAP if incremental else 0.0)
    ch, res, it = lr.point_loads(loads, thetas, F0, slip_iterations=slip_iterations,
                                 incremental=incremental)
    fx, fy = force_vectors(lr.nx, lr.ny, ch["dfn"], ch["dft"])
    info = {
        "residual": ("relative residual |K u - F| / |F| of the linear solve", "1", res),
        "n_sliding": ("contacts treated as sliding (incremental: at the end)", "1",
                      it["n_sliding_end"] if incremental else it["n_sliding"]),
    }
    if incremental:
        info.update({
            "path_status": ("0: the path reached F0; 1: out of events; 2: no quasi-static "
                            "branch beyond path_lam (a mechanism, or the load stalled): such a "
                            "load's profiles are NaN and left out of the ensemble", "1",
                            it["status"]),
            "path_lam": ("fraction of F0 the quasi-static path reached", "1", it["lam"]),
            "path_events": ("contact state changes along the path", "1", it["events"]),
            "n_slid": ("contacts sticking before that slid on the path", "1", it["n_slid"]),
            "n_opened": ("contacts opened on the path", "1", it["n_opened"]),
            "n_closed": ("contacts closed on the path (opened ones again, or pairs apart by "
                         "less than near_gap in the static layer)", "1", it["n_closed"]),
            "u_max": ("largest displacement of a grain on the path", "<d>", it["u_max"]),
            "path_unresolved": ("states on the path left inconsistent after MAX_PIVOTS state "
                                "changes at one load (0 in every layer measured but the "
                                "synthetic ones)", "1", it["unresolved"]),
        })
    elif slip_iterations > 0:
        info.update({
            "coulomb_iterations": ("re-solves of the Coulomb (active-set) correction", "1", it["iterations"]),
            "coulomb_status": ("0: classification converged; 1: out of iterations; 2: stopped "
                               "where the next contact state moved grains by more than U_MAX", "1",
                               it["status"]),
            "n_opened": ("contacts opened by the response", "1", it["n_opened"]),
            "n_slid": ("contacts sticking before that slide in the response", "1", it["n_slid"]),
        })
    else:
        opened, slip = lr.violations(ch)
        info.update({
            "n_would_open": ("contacts whose normal force the response would make negative", "1", opened),
            "n_would_slip": ("sticking contacts the response would push beyond Coulomb", "1", slip),
        })
    frac = float(lr.sliding.sum()) / max(1, lr.sliding.size)
    extra = {"n_sliding": int(lr.sliding.sum()), "n_removed_grains": lr.n_removed,
             "regularisation": float(reg), "quasi_sliding_eps": float(eps),
             "coulomb_correction": int(slip_iterations), "quasi_sliding_fraction": frac}
    if frac > QUASI_SLIDING_WARN:
        log.warning(
            "%s layer at alpha %s: %.1f %% of its contacts are within eps = %g of the Coulomb "
            "cone (more than %.0f %%); the linear response departs from the DEM relaxation on "
            "such layers (GG near alpha_c: 16-30 %% on the mean profiles, docs/response.md); "
            "method='incremental' follows it (3-7 %% there)", ds.attrs.get("prep", "?"), ds.attrs.get("alpha", "?"),
            100 * frac, eps, 100 * QUASI_SLIDING_WARN)
    if incremental:
        extra["near_gap"] = float(NEAR_GAP)
        extra["n_near_pairs"] = int(lr.ci.size - lr.n_static)
    return fx, fy, ch, info, extra, lr


def _field(state, k):
    """Array ``k`` of a relaxed state (a mapping of arrays or a Layer-like Dataset)."""
    v = state[k]
    return np.asarray(v.values if hasattr(v, "values") else v)


def _state_contacts(state, ys, L):
    c = Contacts.from_arrays(_field(state, "x"), _field(state, "y"), _field(state, "contact_i"),
                             _field(state, "contact_j"), L, ys)
    fx, fy = force_vectors(_field(state, "nx"), _field(state, "ny"), _field(state, "fn"),
                           _field(state, "ft"))
    return c, tn_components(fx, fy)


def _pair_forces(state):
    """Contacts of a state keyed ``lo * n + hi`` (sorted), with the force of grain lo on
    grain hi, simulation frame: (keys, fx, fy)."""
    i = _field(state, "contact_i").astype(np.int64)
    j = _field(state, "contact_j").astype(np.int64)
    fx, fy = force_vectors(_field(state, "nx"), _field(state, "ny"), _field(state, "fn"),
                           _field(state, "ft"))
    sgn = np.where(i < j, 1.0, -1.0)
    key = np.minimum(i, j) * _field(state, "x").size + np.maximum(i, j)
    o = np.argsort(key, kind="stable")
    return key[o], (sgn * fx)[o], (sgn * fy)[o]


def _force_difference(base_state, state, ys, L, base_pairs=None):
    """Change of every contact force from ``base_state`` to ``state`` (a contact absent
    from one counts as zero force there), on the geometry of ``base_state``: the union of
    the two states' contacts, with the baseline positions. ``base_pairs``: the baseline's
    :func:`_pair_forces`, when already known. Returns (Contacts, (d_t, d_n))."""
    k0, fx0, fy0 = _pair_forces(base_state) if base_pairs is None else base_pairs
    k1, fx1, fy1 = _pair_forces(state)
    keys = np.union1d(k0, k1)
    dfx = np.zeros(keys.size); dfy = np.zeros(keys.size)
    a, b = np.searchsorted(keys, k1), np.searchsorted(keys, k0)
    dfx[a] += fx1; dfy[a] += fy1
    dfx[b] -= fx0; dfy[b] -= fy0
    n = _field(base_state, "x").size
    c = Contacts.from_arrays(_field(base_state, "x"), _field(base_state, "y"), keys // n,
                             keys % n, L, ys)
    return c, tn_components(dfx, dfy)


GEOMETRIES = ("baseline", "own")


def _dynamic_profiles(res, ds, contacts, base, t_load, t_over_h, h, strip, w, b, ys, L,
                      base_state=None, geometry="baseline"):
    """Strip profiles and period integrals of relaxed states ``res[g][m]`` minus the
    baseline ``base = (contacts, (f_t, f_n))`` (see the module docstring for the two
    accepted forms; ``contacts``: the static layer's, for the ``dfn`` form). State form:
    ``geometry="baseline"`` coarse-grains the change of each contact force on the
    geometry of ``base_state`` (the paper's "difference of the contact forces after and
    before"); ``"own"`` subtracts the stress of the baseline from that of the state, each
    with its own geometry (it also counts the static forces times the change of the
    branch vectors, a term of order f_static / kn per contact)."""
    G, T = len(res), len(res[0])
    sigma = np.empty((G, T, 3, np.size(t_over_h)))
    sums = np.empty((2, G, T))
    info = {k: np.full((G, T), -1, np.int64) for k in DYNAMIC_COUNTS}
    dn = strip["depth_n"]
    own = geometry == "own"
    base_pairs = None if own or base_state is None else _pair_forces(base_state)
    for g in range(G):
        pts = profile_points(t_load[g], t_over_h, h)
        if own:
            before = strip_profiles(base[0], *base[1], pts, dn, w=w, b=b)
            sb = np.asarray(period_integrals(base[0], *base[1], t_load[g], dn, w=w, b=b))
        for m in range(T):
            st = res[g][m]
            if "dfn" in st:
                d_t, d_n = tn_components(*force_vectors(ds["nx"].values, ds["ny"].values,
                                                        np.asarray(st["dfn"]), np.asarray(st["dft"])))
                sigma[g, m] = strip_profiles(contacts, d_t, d_n, pts, dn, w=w, b=b)
                sums[:, g, m] = period_integrals(contacts, d_t, d_n, t_load[g], dn, w=w, b=b)
            elif not own:
                c1, f1 = _force_difference(base_state, st, ys, L, base_pairs)
                sigma[g, m] = strip_profiles(c1, *f1, pts, dn, w=w, b=b)
                sums[:, g, m] = period_integrals(c1, *f1, t_load[g], dn, w=w, b=b)
            else:
                c1, f1 = _state_contacts(st, ys, L)
                sigma[g, m] = strip_profiles(c1, *f1, pts, dn, w=w, b=b) - before
                sums[:, g, m] = np.asarray(period_integrals(c1, *f1, t_load[g], dn, w=w, b=b)) - sb
            for k, v in dict(st.get("diagnostics", {}) or {}).items():
                if k in DYNAMIC_COUNTS:
                    info[k][g, m] = int(v)
    return sigma, sums, info


def respond(layer_ds, thetas=(0.0, -60.0, 60.0), n_loads=DEFAULT_N_LOADS, *, method="linear",
            seed=None, w=COARSE_GRAINING_W, F0=DEFAULT_F0, t_over_h=T_OVER_H, strip_b=STRIP_B,
            eps=QUASI_SLIDING_EPS, reg=REGULARISATION, load_depth_min=LOAD_DEPTH_MIN,
            load_depth_max=LOAD_DEPTH_MAX, surface_tol=None, load_grains=None, store_forces=False, slip_iterations=0, dynamic_baseline="relaxed",
            dynamic_geometry="baseline", **dynamic_kwargs):
    """Per-load bottom profiles of one layer (see :mod:`.profiles` for depth and kernel).

    Parameters: ``thetas`` overload angles (degrees); ``n_loads`` load points
    (:mod:`.loads`), drawn from ``seed`` (default: the layer's seed) unless ``load_grains``
    gives them, with their top ``load_depth_min`` to ``load_depth_max`` <d> below the local
    surface (or, with ``surface_tol``, the former top-layer rule); ``method`` ``"linear"`` (:mod:`.linear`: one solve, the
    infinitesimal-load response), ``"incremental"`` (:mod:`.incremental`: the quasi-static
    Coulomb path to F0; loads without one have NaN profiles) or ``"dynamic"`` (DEM relaxation);
    ``w`` coarse-graining length (<d>, Goldhirsch-Goldenberg convention, std = w/sqrt(2));
    ``F0`` overload (<m> g; a negative F0 reverses the force, the profiles and sums are
    still divided by F0, so a linear, reversible response gives the same numbers); ``t_over_h`` profile grid; ``strip_b`` strip thickness (<d>);
    ``eps`` quasi-sliding threshold; ``reg`` regularisation of the linear solve;
    ``store_forces`` keeps the per-contact force changes ``dfn``, ``dft`` (static frame);
    ``slip_iterations > 0`` (linear method) applies the Coulomb active-set correction of
    :meth:`.linear.LinearResponse.solve_coulomb` per load and angle (then not linear in F0);
    ``dynamic_baseline`` (dynamic method, state form; default ``"relaxed"``): ``"static"`` subtracts the static
    layer; ``"relaxed"`` subtracts the layer relaxed once more without load under the
    same criterion (one more relaxation per layer), so that the part of the prepared
    layer's residual imbalance that the relaxation removes is not counted as response.
    ``dynamic_geometry`` (state form): ``"baseline"`` (default) coarse-grains the change of
    every contact force on the baseline geometry, as the linear response does; ``"own"``
    the stress after minus the stress before, each with its own geometry.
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
        return out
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
    contacts = Contacts.from_layer(ds)
    f_t0, f_n0 = tn_components(*force_vectors(ds["nx"].values, ds["ny"].values,
                                              ds["fn"].values, ds["ft"].values))
    G, T = loads.size, thetas.size
    t_load = np.mod(ds["x"].values[loads], L)
    sigma = np.empty((G, T, 3, np.size(t_over_h)))
    sums = np.empty((2, G, T))
    if method in ("linear", "incremental"):
        fx, fy, ch, info, extra, lr = _linear_forces(ds, loads, thetas, F0, eps, reg,
                                                     slip_iterations,
                                                     incremental=method == "incremental")
        if lr.ci.size > lr.n_static:      # the near pairs the incremental path may close
            contacts = Contacts.from_arrays(ds["x"].values, ds["y"].values, lr.ci, lr.cj, L, ys)
        d_t, d_n = tn_components(fx, fy)
        for g in range(G):
            pts = profile_points(t_load[g], t_over_h, h)
            sigma[g] = strip_profiles(contacts, d_t[g], d_n[g], pts, strip["depth_n"],
                                      w=w, b=strip_b)
            sums[:, g] = period_integrals(contacts, d_t[g], d_n[g], t_load[g],
                                          strip["depth_n"], w=w, b=strip_b)
        if method == "incremental":
            bad = info["path_status"][2] != 0
            sigma[bad] = np.nan
            sums[:, bad] = np.nan
            if bad.any():
                log.warning("%d of %d (load, theta) pairs have no quasi-static path to F0 = %g "
                            "(the layer would rearrange there); they are left out", bad.sum(),
                            bad.size, F0)
    else:
        mod = _dynamic_module()
        ramp = dynamic_kwargs.get("ramp_time")   # checked by the dynamic module
        if dynamic_baseline not in ("static", "relaxed"):
            raise ValueError(f"dynamic_baseline must be 'static' or 'relaxed', got {dynamic_baseline!r}")
        base = (contacts, (f_t0, f_n0))
        if dynamic_geometry not in GEOMETRIES:
            raise ValueError(f"dynamic_geometry must be one of {GEOMETRIES}, got {dynamic_geometry!r}")
        base_state = ds
        if dynamic_kwargs.get("force_tol") is None and hasattr(mod, "response_criterion"):
            # the baseline (F0 = 0) must be relaxed to the loads' criterion, which scales with F0
            dynamic_kwargs = {**dynamic_kwargs,
                              "force_tol": mod.response_criterion(ds, None, F0).force_tol}
        if dynamic_baseline == "relaxed":
            st0 = mod.respond_dynamic(ds, loads[:1], [0.0], 0.0, **dynamic_kwargs)[0][0]
            if "dfn" in st0:
                raise ValueError("dynamic_baseline='relaxed' needs relaxed states, not dfn/dft")
            base = _state_contacts(st0, ys, L)
            base_state = st0
        res = mod.respond_dynamic(ds, loads, thetas, F0, **dynamic_kwargs)
        sigma, sums, info_arr = _dynamic_profiles(res, ds, contacts, base, t_load, t_over_h,
                                                  h, strip, w, strip_b, ys, L,
                                                  base_state=base_state, geometry=dynamic_geometry)
        extra = {"dynamic_baseline": dynamic_baseline, "dynamic_geometry": dynamic_geometry,
                 "dynamic_force_tol": float(dynamic_kwargs.get("force_tol") or float("nan")),
                 "ramp_time": float(getattr(mod, "RAMP_TIME", 0.0) if ramp is None else ramp)}
        long = {"n_opened": "contacts opened during the relaxation",
                "n_closed": "contacts closed during the relaxation",
                "n_slid": "contacts that reached the Coulomb limit during the relaxation",
                "steps": "DEM steps of the relaxation",
                "static": "1 if the relaxation met the static criterion"}
        info = {k: (long[k] + " (-1: not reported)", "1", v) for k, v in info_arr.items()}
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
    if store_forces and method == "linear":
        from ..io import attrs as _attrs
        out["dfn"] = (("load", "theta", "contact"), ch["dfn"],
                      _attrs("force", "change of the contact force vector along the static n"))
        out["dft"] = (("load", "theta", "contact"), ch["dft"],
                      _attrs("force", "change of the contact force vector along the static t"))
    return out


def response_forces(layer_ds, load_grain, theta, *, F0=DEFAULT_F0, eps=QUASI_SLIDING_EPS,
                    reg=REGULARISATION):
    """(f_t, f_n) per contact of the linear response to one load (for pictures)."""
    ds = _with_frame(layer_ds)
    fx, fy, _, _, _, _ = _linear_forces(ds, [int(load_grain)], [float(theta)], F0, eps, reg)
    return tn_components(fx[0, 0], fy[0, 0])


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
