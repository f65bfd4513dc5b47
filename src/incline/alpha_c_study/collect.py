"""The AlphaCStudy dataset from the layers of every (variant, prep) scan.

Per (variant, prep), from its layers (whatever round made them):

- the static fraction f(alpha) per angle, alpha_c (f crosses 1/2, linear interpolation) and
  the transition width (last angle with every seed static to the first with none), both by
  :func:`incline.prepare.alpha_c.critical_angle`; ``alpha_all_static`` and
  ``alpha_none_static`` are the two ends of that width;
- phi: the mean phi_bulk of the static layers at the ``phi_angles`` lowest angles of the scan
  (where the layer is far from its transition), with its standard error over those layers
  (std / sqrt(n), ddof 1; NaN with fewer than two) and the highest angle used;
- h: the mean measured thickness of its static layers (<d>) and its standard error;
- the scan's status and number of rounds from its last round state (``incline alpha-c-round``).

Per variant: N, aspect and period L of its layers, and the value of each preparation option
that the study varies (``option_<name>``, read from the layers' ``prep_<name>`` attributes,
so the dataset says what was run, not what was asked; an option that older layers do not
record is at its default, which is what they ran); the item-4 parameters of issue 19
(:data:`SHOWN`) are always recorded, and every option as JSON (``options_json``).

Per layer (dimension ``layer``): its variant, prep, alpha, seed, outcome, h and phi_bulk, so
that the datasets of single scans (the workflow writes one per scan as soon as it ends) can
be collected again into the study's (:func:`scans_of`). Angles in degrees, lengths in <d>.
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..datasets import stamp
from ..io import attrs
from ..prepare.alpha_c import critical_angle
from ..stats import mean_se

#: options recorded for every variant, varied or not (issue 19, item 4)
SHOWN = ("kn", "restitution", "kt_over_kn", "mu", "base_spacing", "base_d_scale",
         "dt_over_tc", "max_time", "rolling_friction")


def scan_summary(layers, phi_angles=2):
    """Figures of one (variant, prep) scan from its layers' attributes (dicts with alpha,
    outcome, h, phi_bulk): {alpha: (n_static, n_runs)} and the scalars of the module
    docstring."""
    counts = {}
    for a in layers:
        c = counts.setdefault(float(a["alpha"]), [0, 0])
        c[0] += a["outcome"] == "static"
        c[1] += 1
    angles = np.array(sorted(counts))
    frac = np.array([counts[x][0] / counts[x][1] for x in angles])
    ac, width = critical_angle(angles, frac)
    full = angles[frac >= 1.0]
    lo = float(full.max()) if full.size and math.isfinite(width) else math.nan
    static = [a for a in layers if a["outcome"] == "static"]
    low = set(angles[:phi_angles].tolist())
    phi_layers = [a for a in static if float(a["alpha"]) in low]
    phi, phi_se = mean_se([a["phi_bulk"] for a in phi_layers])
    h, h_se = mean_se([a["h"] for a in static])
    return counts, {
        "alpha_c": ac, "transition_width": width, "alpha_all_static": lo,
        "alpha_none_static": lo + width, "phi": phi, "phi_se": phi_se,
        "phi_n": len(phi_layers),
        "phi_alpha_max": max((float(a["alpha"]) for a in phi_layers), default=math.nan),
        "h": h, "h_se": h_se,
    }


_SCALARS = {
    "alpha_c": ("degree", "unjamming angle: the static fraction falls below 1/2"),
    "transition_width": ("degree", "last angle with every seed static to the first with none"),
    "alpha_all_static": ("degree", "last angle below the transition with every seed static"),
    "alpha_none_static": ("degree", "first angle above it with no seed static"),
    "phi": ("1", "bulk packing fraction, mean over the static layers at the lowest angles"),
    "phi_se": ("1", "standard error of phi over those layers"),
    "phi_n": ("1", "static layers averaged in phi"),
    "phi_alpha_max": ("degree", "highest angle of the layers averaged in phi"),
    "h": ("length", "measured thickness, mean over the static layers"),
    "h_se": ("length", "standard error of h"),
}


LAYER_FIELDS = ("alpha", "seed", "outcome", "h", "phi_bulk")


def scan_from_layers(variant, prep, layers, state=None, resolution=None):
    """One scan (the input of :func:`study_dataset`) from its layers' attributes (Layer
    files) and its last round state: its layers' outcomes, and its options (every
    ``prep_<name>`` attribute, with n_grains, aspect and L), which all its layers must share;
    ``resolution``: the scan's (degrees), recorded."""
    if not layers:
        raise ValueError(f"alpha-c-study: variant {variant} prep {prep} has no layer")
    options = None
    rows = []
    for a in layers:
        if a.get("prep") != prep:
            raise ValueError(f"alpha-c-study: variant {variant}: a layer of {a.get('prep')} "
                             f"given as {prep}")
        # a layer made by `incline prepare` has them all; another Layer (a test stack) has
        # the contract's attributes only: -1 / NaN for the rest
        opts = {"n_grains": int(a.get("n_grains", -1)),
                "aspect": float(a.get("prep_aspect", math.nan)), "L": float(a["L"])}
        opts.update({k[5:]: _plain(a[k]) for k in a if k.startswith("prep_")
                     and k[5:] not in ("prep", "alpha", "seed", "n_grains", "aspect")})
        if options is None:
            options = opts
        diff = sorted(k for k in set(opts) | set(options) if str(opts.get(k)) != str(options.get(k)))
        if diff:
            raise ValueError(f"alpha-c-study: the layers of variant {variant} prep {prep} "
                             f"differ in {diff}")
        rows.append({k: _plain(a.get(k, -1 if k == "seed" else math.nan)) for k in LAYER_FIELDS})
    return {"variant": variant, "prep": prep, "options": options, "layers": rows,
            "status": "" if state is None else str(state["status"]),
            "rounds": -1 if state is None else int(state["round"]) + 1,
            "resolution": math.nan if resolution is None else float(resolution)}


def _plain(v):
    """A numpy scalar as a Python one (JSON, comparisons)."""
    return v.item() if hasattr(v, "item") else v


def scans_of(ds):
    """The scans that made the AlphaCStudy ``ds`` (its layer table and options), to be
    collected again with others (:func:`study_dataset`)."""
    import json

    out = []
    for v in ds.variant.values:
        options = json.loads(str(ds["options_json"].sel(variant=v).values))
        for p in ds.prep.values:
            sel = (ds["layer_variant"].values == v) & (ds["layer_prep"].values == p)
            if not sel.any():
                continue
            rows = [{k: _plain(ds[f"layer_{k}"].values[i]) for k in LAYER_FIELDS}
                    for i in np.flatnonzero(sel)]
            r = ds.sel(variant=v, prep=p)
            out.append({"variant": str(v), "prep": str(p), "options": options, "layers": rows,
                        "status": str(r["scan_status"].values), "rounds": int(r["scan_rounds"]),
                        "resolution": float(ds["resolution"].sel(variant=v))})
    return out


def study_dataset(scans, *, reference=None, phi_angles=2) -> xr.Dataset:
    """The AlphaCStudy dataset (module docstring) of ``scans`` (:func:`scan_from_layers`,
    :func:`scans_of`). ``reference``: the variant the others are compared with."""
    import json

    scans = list(scans)
    if not scans:
        raise ValueError("alpha-c-study: no scan given")
    variants = list(dict.fromkeys(s["variant"] for s in scans))
    preps = [p for p in ("GG", "RL", "AV") if any(s["prep"] == p for s in scans)]
    if reference is not None and reference not in variants:
        raise ValueError(f"alpha-c-study: reference {reference!r} is not among the variants "
                         f"{variants}")
    done, options, resolution = {}, {}, {}
    defaults = _option_defaults()
    for s in scans:
        key = (s["variant"], s["prep"])
        if key in done:
            raise ValueError(f"alpha-c-study: variant {key[0]} prep {key[1]} given twice")
        resolution.setdefault(s["variant"], s.get("resolution", math.nan))
        got = options.setdefault(s["variant"], s["options"])
        # an option one scan's layers do not record (they predate it) ran at its default
        diff = sorted(k for k in set(got) | set(s["options"])
                      if str(got.get(k, defaults.get(k))) != str(s["options"].get(k, defaults.get(k)))
                      and k not in ("L",))
        if diff:
            raise ValueError(f"alpha-c-study: the scans of variant {key[0]} differ in {diff}")
        done[key] = scan_summary(s["layers"], phi_angles) + (s,)
    alphas = sorted({a for counts, _, _ in done.values() for a in counts})
    nv, npr, na = len(variants), len(preps), len(alphas)
    n_static = np.full((nv, npr, na), np.nan)
    n_runs = np.full((nv, npr, na), np.nan)
    scal = {k: np.full((nv, npr), np.nan) for k in _SCALARS}
    status = np.full((nv, npr), "", dtype=object)
    rounds = np.full((nv, npr), -1, dtype=np.int64)
    for (v, p), (counts, figs, s) in done.items():
        i, j = variants.index(v), preps.index(p)
        for a, (k_s, k_r) in counts.items():
            n_static[i, j, alphas.index(a)] = k_s
            n_runs[i, j, alphas.index(a)] = k_r
        for k in _SCALARS:
            scal[k][i, j] = figs[k]
        status[i, j], rounds[i, j] = s["status"], s["rounds"]
    with np.errstate(invalid="ignore", divide="ignore"):
        frac = n_static / n_runs
    dims3, dims2 = ("variant", "prep", "alpha"), ("variant", "prep")
    ds = xr.Dataset(
        {"n_static": (dims3, n_static, attrs("1", "layers that reached static equilibrium")),
         "n_runs": (dims3, n_runs, attrs("1", "layers prepared (NaN: angle not scanned)")),
         "static_fraction": (dims3, frac, attrs("1", "fraction of seeds reaching a static layer")),
         "scan_status": (dims2, status.astype(str), {"long_name": "how the adaptive scan ended "
                                                     "('': no state given)"}),
         "scan_rounds": (dims2, rounds, attrs("1", "rounds of the scan (-1: no state given)"))},
        coords={"variant": ("variant", variants), "prep": ("prep", preps),
                "alpha": ("alpha", np.array(alphas, float), attrs("degree", "substrate tilt angle"))})
    for k, (u, name) in _SCALARS.items():
        ds[k] = (dims2, scal[k], attrs(u, name))
    rows = [(s["variant"], s["prep"], r) for s in scans for r in s["layers"]]
    ds["layer_variant"] = ("layer", np.array([v for v, _, _ in rows], dtype=str))
    ds["layer_prep"] = ("layer", np.array([p for _, p, _ in rows], dtype=str))
    ds["layer_alpha"] = ("layer", np.array([float(r["alpha"]) for *_, r in rows]),
                         attrs("degree", "tilt of the layer"))
    ds["layer_seed"] = ("layer", np.array([int(r["seed"]) for *_, r in rows], np.int64))
    ds["layer_outcome"] = ("layer", np.array([str(r["outcome"]) for *_, r in rows], dtype=str))
    ds["layer_h"] = ("layer", np.array([float(r["h"]) for *_, r in rows]),
                     attrs("length", "measured thickness of the layer"))
    ds["layer_phi_bulk"] = ("layer", np.array([float(r["phi_bulk"]) for *_, r in rows]),
                            attrs("1", "bulk packing fraction of the layer"))
    ds["options_json"] = ("variant", np.array([json.dumps(options[v], sort_keys=True)
                                               for v in variants], dtype=str),
                          {"long_name": "the variant's prepare options (JSON), from its layers"})
    ds["resolution"] = ("variant", np.array([resolution[v] for v in variants], float),
                        attrs("degree", "resolution the variant's scans were asked for"))
    _variant_options(ds, options, variants)
    ds.attrs.update(reference=reference or "", phi_angles=int(phi_angles))
    return stamp(ds, "AlphaCStudy")


def _option_defaults():
    """PrepareConfig's default of each preparation option."""
    import dataclasses

    from ..prepare.settings import PrepareConfig
    return {f.name: f.default for f in dataclasses.fields(PrepareConfig)
            if f.default is not dataclasses.MISSING}


def _variant_options(ds, options, variants):
    """n_grains, aspect, L and option_<name> per variant (module docstring). An option that a
    variant's layers do not record (they predate it) is at its default: every option is added
    with a default that leaves the layers as they were, so a scan run before it ran at it."""
    defaults = _option_defaults()
    names = sorted({k for v in variants for k in options[v]} - {"n_grains", "aspect", "L"})
    options = {v: {**{k: defaults[k] for k in names if k in defaults}, **options[v]}
               for v in variants}
    varied = [k for k in names if len({str(options[v].get(k)) for v in variants}) > 1]
    ds["n_grains"] = ("variant", np.array([options[v]["n_grains"] for v in variants], np.int64),
                      attrs("1", "mobile grains N of the variant's layers"))
    ds["aspect"] = ("variant", np.array([options[v]["aspect"] for v in variants]),
                    attrs("1", "aspect h/L that sized the box"))
    ds["L"] = ("variant", np.array([options[v]["L"] for v in variants]),
               attrs("length", "period of the box"))
    for k in sorted(set(SHOWN) | set(varied)):
        col = [options[v].get(k) for v in variants]
        if all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in col):
            ds[f"option_{k}"] = ("variant", np.array(col, float), {"long_name": f"prepare option {k}"})
        else:
            ds[f"option_{k}"] = ("variant", np.array([str(c) for c in col]),
                                 {"long_name": f"prepare option {k}"})
    ds.attrs["varied"] = " ".join(varied)
