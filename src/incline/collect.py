"""The fan-in of the study: every per-step dataset into one **summary** dataset.

:func:`layer_outcomes` tabulates the layers (``incline outcomes``); :func:`collect` gathers the
outcome table, the Profiles and fit datasets of each (prep, alpha), the aggregated Micro
datasets, the alpha_c scans and two single layers for pictures into one xarray Dataset
(``incline collect``), the only file the figures and the table read.

Design axes are coordinates: ``prep``, ``alpha`` (degree; the union of every preparation's
grid, NaN where a preparation has no such angle), ``seed``, ``theta``, ``component``, ``t``
(t/h), ``tau_grid``, ``n`` (depth/h), ``mobilisation``, ``psi``, ``psi_fit``, ``lobe``,
``trough``, ``scan_alpha`` (the alpha_c scan). Every (prep, alpha) without a static layer
keeps NaN profiles and fit values and ``fit_status = 0``; the outcome of each layer is
``layer_outcome`` (1 static, 0 flowing, -1 not in the design).

The two picture layers: ``snap_*`` (figure 1: grains, contacts, the phi(n), Z(n) profiles
of that layer) and ``slide_*`` (figure 6d: the layer nearest alpha_c and which of its
contacts are quasi-sliding), each with the grain and contact variables of the Layer dataset.
"""
from __future__ import annotations

import math
import numpy as np
import xarray as xr

from .datasets import stamp
from .io import attrs, read_netcdf

PREPS = ("GG", "RL", "AV")
OUTCOME_CODES = {"static": 1, "flowing": 0}
LAYER_NUMBERS = ("h", "phi_bulk", "wall_time", "sim_time", "L", "n_grains")
FIT_SCALARS = ("tau", "R", "T", "nu21", "G_over_E1", "E2_over_E1", "nu12")
MICRO_SCALARS = ("Z", "Z_star", "phi", "S", "S_bulk", "mobilisation_mean", "frac_own_weight")
MICRO_CURVES = {"mobilisation_pdf": "mobilisation", "P_psi": "psi", "P_psi_fit": "psi_fit",
                "psi_lobe": "lobe", "psi_trough": "trough", "phi_profile": "n",
                "Z_profile": "n"}


def _open_attrs(path) -> dict:
    with xr.open_dataset(path, engine="netcdf4") as ds:
        return dict(ds.attrs)


def layer_outcomes(paths) -> xr.Dataset:
    """One row (``layer`` dimension) per Layer file: prep, alpha, seed, outcome and the
    layer's measured numbers (``h``, ``phi_bulk``, wall and simulated time, ...)."""
    rows = [_open_attrs(p) for p in paths]
    if not rows:
        raise ValueError("no layer file given")
    for p, a in zip(paths, rows):
        missing = [k for k in ("prep", "alpha", "seed", "outcome") if k not in a]
        if missing:
            raise ValueError(f"{p}: layer file lacks attributes {missing}")
    ds = xr.Dataset({
        "layer_prep": ("layer", np.array([str(a["prep"]) for a in rows], dtype=object),
                       attrs("1", "preparation protocol")),
        "layer_alpha": ("layer", np.array([float(a["alpha"]) for a in rows]),
                        attrs("degree", "substrate tilt angle")),
        "layer_seed": ("layer", np.array([int(a["seed"]) for a in rows], np.int64),
                       attrs("1", "seed of the layer")),
        "layer_outcome": ("layer", np.array([str(a["outcome"]) for a in rows], dtype=object),
                          attrs("1", "static or flowing")),
        "layer_file": ("layer", np.array([str(p) for p in paths], dtype=object),
                       attrs("1", "path of the Layer file")),
    })
    for k in LAYER_NUMBERS:
        vals = np.array([float(a.get(k, np.nan)) for a in rows])
        ds[f"layer_{k}"] = ("layer", vals, attrs("1", f"layer attribute {k} (NaN: not recorded)"))
    ds.attrs["title"] = "outcomes of the layers of the study"
    ds.attrs["n_static"] = int(sum(a["outcome"] == "static" for a in rows))
    ds.attrs["n_flowing"] = int(sum(a["outcome"] != "static" for a in rows))
    return stamp(ds, "Outcomes")


def _key(a) -> float:
    return round(float(a), 6)


def _index(values, v):
    """Position of v in the float coordinate values (exact to 1e-6)."""
    for i, x in enumerate(values):
        if abs(float(x) - float(v)) < 1e-6:
            return i
    raise KeyError(v)


def _pa(ds_or_attrs) -> tuple[str, float]:
    a = ds_or_attrs.attrs if hasattr(ds_or_attrs, "attrs") else ds_or_attrs
    if "prep" not in a or "alpha" not in a:
        raise ValueError("dataset lacks the prep / alpha attributes that place it in the design")
    return str(a["prep"]), float(a["alpha"])


def _picture_layer(prefix, layer_path, micro_path, kind) -> xr.Dataset:
    lay = read_netcdf(layer_path)
    mic = read_netcdf(micro_path) if micro_path else None
    g, c = f"{prefix}_grain", f"{prefix}_contact"
    out = xr.Dataset()
    for v in ("x", "y", "radius", "fixed"):
        out[f"{prefix}_{v}"] = (g, lay[v].values, dict(lay[v].attrs))
    for v in ("contact_i", "contact_j", "nx", "ny", "fn", "ft"):
        out[f"{prefix}_{v}"] = (c, lay[v].values, dict(lay[v].attrs))
    if mic is not None:
        if kind == "snapshot":
            for v in ("phi_profile", "Z_profile"):
                if v in mic:
                    out[f"{prefix}_{v}"] = ("n", mic[v].values, dict(mic[v].attrs))
        if "sliding_contact" in mic:
            flag = np.zeros(lay.sizes["contact"], np.int8)
            idx = mic["sliding_contact"].values.astype(np.int64)
            flag[idx[(idx >= 0) & (idx < flag.size)]] = 1
            out[f"{prefix}_quasi_sliding"] = (c, flag, attrs(
                "1", "1 for a quasi-sliding contact (mobilisation >= 1 - epsilon)"))
    for k in ("prep", "alpha", "seed", "L", "h", "y_surface", "y_base", "mu", "outcome"):
        if k in lay.attrs:
            out.attrs[f"{prefix}_{k}"] = lay.attrs[k]
    if mic is not None and "micro_epsilon" in mic.attrs:
        out.attrs[f"{prefix}_epsilon"] = mic.attrs["micro_epsilon"]
    return out


def _read_alpha_c(path) -> dict:
    """One preparation's scan (``incline alpha-c``): alpha_c, width, static fraction."""
    ds = read_netcdf(path)
    if "prep" in ds.dims:
        if ds.sizes["prep"] != 1:
            raise ValueError(f"{path}: an alpha_c file of the workflow holds one preparation")
        ds = ds.isel(prep=0)
    prep = str(ds["prep"].values) if "prep" in ds.coords else str(ds.attrs.get("prep", ""))
    width = "transition_width" if "transition_width" in ds else "alpha_c_width"
    out = {"prep": prep, "alpha_c": float(ds["alpha_c"].values),
           "width": float(ds[width].values) if width in ds else math.nan,
           "alphas": ds["alpha"].values.astype(float),
           "fraction": ds["static_fraction"].values.astype(float)}
    if "n_runs" in ds:
        out["n_runs"] = ds["n_runs"].values.astype(float)
    return out


# ---------------------------------------------------------------- direct elastic tensor
DIRECT_KIND = "ElasticDirectAggregate"     # incline.homogenise.direct.KIND
DIRECT_NUMBERS = {"tau": "tau_direct", "G_over_E1": "G_over_E1_direct",
                  "E2_over_E1": "E2_over_E1_direct", "nu21": "nu21_direct",
                  "R": "R_direct", "T": "T_direct", "En_over_Et": "En_over_Et_direct"}


def _direct_variables(ds, direct, P, A) -> xr.Dataset:
    """``<name>_direct`` and ``<name>_direct_stderr`` (prep, alpha) from the aggregates of
    ``incline elastic-direct-aggregate`` (NaN where there is none), and
    ``n_layers_direct``."""
    nP, nA = len(P), len(A)
    val = {k: np.full((nP, nA), np.nan) for k in DIRECT_NUMBERS}
    err = {k: np.full((nP, nA), np.nan) for k in DIRECT_NUMBERS}
    nlay = np.zeros((nP, nA), np.int64)
    meta = {}
    for d in direct:
        p, a = _pa(d)
        if p not in P:
            continue
        i, j = P.index(p), _index(A, a)
        nlay[i, j] = int(d.attrs.get("n_layers", 0))
        for k in DIRECT_NUMBERS:
            if k in d:
                val[k][i, j] = float(d[k].values)
                meta[k] = dict(d[k].attrs)
            if f"{k}_stderr" in d:
                err[k][i, j] = float(d[f"{k}_stderr"].values)
    for k, name in DIRECT_NUMBERS.items():
        m = {kk: v for kk, v in meta.get(k, {"units": "1", "long_name": k}).items()
             if kk != "ancillary_variables"}
        ds[name] = (("prep", "alpha"), val[k], dict(m, ancillary_variables=f"{name}_stderr"))
        ds[f"{name}_stderr"] = (("prep", "alpha"), err[k], attrs(
            m.get("units", "1"), f"standard error of {name} (bootstrap over layers)"))
    ds["n_layers_direct"] = (("prep", "alpha"), nlay, attrs(
        "1", "static layers in the direct elastic tensor"))
    return ds


def collect(outcomes, profiles=(), fits=(), micro=(), alpha_c=(), snapshot=None,
            sliding=None, preps=None, scale="", config=None) -> xr.Dataset:
    """The summary dataset (module docstring). Arguments are paths (or, for ``outcomes``,
    a dataset); ``snapshot`` and ``sliding`` are (layer path, micro path) or None."""
    out_ds = outcomes if isinstance(outcomes, xr.Dataset) else read_netcdf(outcomes)
    prof = [read_netcdf(p) for p in profiles]
    fit = [read_netcdf(p) for p in fits]
    # aggregates of the direct elastic tensor may come among the fits (_direct_variables)
    direct = [d for d in fit if d.attrs.get("kind") == DIRECT_KIND]
    fit = [d for d in fit if d.attrs.get("kind") != DIRECT_KIND]
    mic = [read_netcdf(p) for p in micro]
    scans = [_read_alpha_c(p) for p in alpha_c]

    lp = [str(p) for p in out_ds["layer_prep"].values]
    la = out_ds["layer_alpha"].values.astype(float)
    ls = out_ds["layer_seed"].values.astype(np.int64)
    seen = set(lp) | {_pa(d)[0] for d in prof + fit + mic + direct}
    P = [p for p in (preps or PREPS) if p in seen or preps]
    A = sorted({_key(a) for a in la} | {_key(_pa(d)[1]) for d in prof + fit + mic + direct})
    S = sorted(set(int(s) for s in ls))
    nP, nA, nS = len(P), len(A), len(S)
    coords = {
        "prep": ("prep", np.array(P, dtype=object), attrs("1", "preparation protocol")),
        "alpha": ("alpha", np.array(A, float), attrs("degree", "substrate tilt angle")),
        "seed": ("seed", np.array(S, np.int64), attrs("1", "seed of the layer")),
    }
    ds = xr.Dataset(coords={k: v for k, v in coords.items()})

    # layers and their outcomes
    code = np.full((nP, nA, nS), -1, np.int8)
    nums = {k: np.full((nP, nA, nS), np.nan) for k in LAYER_NUMBERS}
    for r, (p, a, s, o) in enumerate(zip(lp, la, ls, out_ds["layer_outcome"].values)):
        if p not in P:
            continue
        i, j, k = P.index(p), _index(A, a), S.index(int(s))
        code[i, j, k] = OUTCOME_CODES.get(str(o), 0)
        for n in LAYER_NUMBERS:
            nums[n][i, j, k] = float(out_ds[f"layer_{n}"].values[r])
    ds["layer_outcome"] = (("prep", "alpha", "seed"), code, attrs(
        "1", "outcome of the layer", flag_values=[-1, 0, 1],
        flag_meanings="not_in_design flowing static"))
    units = {"h": "length", "L": "length", "wall_time": "s", "sim_time": "time"}
    for n in LAYER_NUMBERS:
        ds[f"layer_{n}"] = (("prep", "alpha", "seed"), nums[n],
                            attrs(units.get(n, "1"), f"layer {n} (NaN: flowing or not recorded)"))
    ds["n_static"] = (("prep", "alpha"), (code == 1).sum(-1).astype(np.int64),
                      attrs("1", "number of static layers"))
    ds["n_flowing"] = (("prep", "alpha"), (code == 0).sum(-1).astype(np.int64),
                       attrs("1", "number of flowing layers (outcomes, left out of averages)"))
    ds["in_design"] = (("prep", "alpha"), (code >= 0).any(-1).astype(np.int8),
                       attrs("1", "1 where the (prep, alpha) is part of the design"))

    # profiles and fits
    ref = prof[0] if prof else (fit[0] if fit else None)
    if ref is not None:
        ds = ds.assign_coords({c: (c, ref[c].values, dict(ref[c].attrs))
                               for c in ("theta", "component", "t")})
        shape = (nP, nA, ref.sizes["theta"], ref.sizes["component"], ref.sizes["t"])
        dims5 = ("prep", "alpha", "theta", "component", "t")
        arrs = {n: np.full(shape, np.nan) for n in ("sigma", "sigma_std", "sigma_fit")}
        n_loads = np.zeros((nP, nA), np.int64)
        n_layers = np.zeros((nP, nA), np.int64)
        prof_h = np.full((nP, nA), np.nan)
        depth = np.full((nP, nA), np.nan)
        for d in prof:
            p, a = _pa(d)
            i, j = P.index(p), _index(A, a)
            d = d.reindex_like(ref[["theta", "component", "t"]], method=None)
            arrs["sigma"][i, j] = d["sigma"].transpose("theta", "component", "t").values
            arrs["sigma_std"][i, j] = d["sigma_std"].transpose("theta", "component", "t").values
            n_loads[i, j] = int(d.attrs.get("n_loads", 0))
            # distinct layers: with load batches a layer gives several response files
            seeds = np.atleast_1d(d.attrs.get("layer_seeds", []))
            n_layers[i, j] = (len(set(int(v) for v in seeds)) if seeds.size
                              else int(d.attrs.get("n_layers", 0)))
            prof_h[i, j] = float(d.attrs.get("h", np.nan))
            depth[i, j] = float(d.attrs.get("depth", np.nan))
        fitv = {n: np.full((nP, nA), np.nan) for n in FIT_SCALARS}
        fite = {n: np.full((nP, nA), np.nan) for n in FIT_SCALARS}
        dmin = np.full((nP, nA), np.nan)
        status = np.zeros((nP, nA), np.int8)
        tau_grid = fit[0]["tau_grid"].values if fit else np.arange(0.0, 180.0, 1.0)
        ms = max([d.sizes.get("R_grid", 0) for d in fit] + [1])
        mt = max([d.sizes.get("T_grid", 0) for d in fit] + [1])
        dtau = np.full((nP, nA, tau_grid.size), np.nan)
        rmap = np.full((nP, nA, ms), np.nan)
        tmap = np.full((nP, nA, mt), np.nan)
        drt = np.full((nP, nA, ms, mt), np.nan)
        for d in fit:
            p, a = _pa(d)
            i, j = P.index(p), _index(A, a)
            status[i, j] = 1
            for n in FIT_SCALARS:
                if n in d:
                    fitv[n][i, j] = float(d[n].values)
                if f"{n}_stderr" in d:
                    fite[n][i, j] = float(d[f"{n}_stderr"].values)
            dmin[i, j] = float(d["Delta_min"].values) if "Delta_min" in d else np.nan
            if "sigma_fit" in d:
                sf = d["sigma_fit"].reindex_like(ref[["theta", "component", "t"]])
                arrs["sigma_fit"][i, j] = sf.transpose("theta", "component", "t").values
            if "Delta_tau" in d:
                dt = d["Delta_tau"].interp(tau_grid=tau_grid) if not np.array_equal(
                    d["tau_grid"].values, tau_grid) else d["Delta_tau"]
                dtau[i, j] = dt.values
            if "Delta_RT" in d:
                nr, nt = d.sizes["R_grid"], d.sizes["T_grid"]
                rmap[i, j, :nr] = d["R_grid"].values
                tmap[i, j, :nt] = d["T_grid"].values
                drt[i, j, :nr, :nt] = d["Delta_RT"].transpose("R_grid", "T_grid").values
        ds["sigma"] = (dims5, arrs["sigma"], attrs(
            "1", "mean bottom stress response sigma_ij h / F0 over loads",
            ancillary_variables="sigma_std"))
        ds["sigma_std"] = (dims5, arrs["sigma_std"], attrs(
            "1", "standard deviation over loads of sigma_ij h / F0"))
        ds["sigma_fit"] = (dims5, arrs["sigma_fit"], attrs(
            "1", "elastic fit of the bottom stress response sigma_ij h / F0"))
        ds["n_loads"] = (("prep", "alpha"), n_loads, attrs("1", "loads in the ensemble"))
        ds["n_layers_profiles"] = (("prep", "alpha"), n_layers,
                                   attrs("1", "static layers in the ensemble"))
        ds["profile_h"] = (("prep", "alpha"), prof_h, attrs("length", "mean layer thickness h"))
        ds["profile_depth"] = (("prep", "alpha"), depth,
                               attrs("1", "depth of the bottom profiles, units of h"))
        ds["fit_status"] = (("prep", "alpha"), status, attrs(
            "1", "1: fitted; 0: missing (no static layer, or not in the design)",
            flag_values=[0, 1], flag_meanings="missing fitted"))
        long = {"tau": ("degree", "orthotropic angle tau from +n to the stiff axis"),
                "R": ("1", "R = E2 (1/G - nu12/E1 - nu21/E2)/2"), "T": ("1", "T = E2/E1"),
                "nu21": ("1", "Poisson coefficient nu21"),
                "G_over_E1": ("1", "shear modulus over stiff Young modulus G/E1"),
                "E2_over_E1": ("1", "soft over stiff Young modulus E2/E1"),
                "nu12": ("1", "Poisson coefficient nu12")}
        for n in FIT_SCALARS:
            u, ln = long[n]
            ds[n] = (("prep", "alpha"), fitv[n], attrs(u, ln, ancillary_variables=f"{n}_stderr"))
            ds[f"{n}_stderr"] = (("prep", "alpha"), fite[n], attrs(u, f"standard error of {n}"))
        ds["Delta_min"] = (("prep", "alpha"), dmin, attrs("1", "minimum of Delta (Eq. DefDelta)"))
        ds = ds.assign_coords(tau_grid=("tau_grid", tau_grid, attrs(
            "degree", "orthotropic angle of the Delta(tau) curve")))
        ds["Delta_tau"] = (("prep", "alpha", "tau_grid"), dtau, attrs(
            "1", "Delta minimised over R, T, nu21 at each tau"))
        ds["R_map"] = (("prep", "alpha", "R_index"), rmap, attrs("1", "R of the Delta(R, T) map"))
        ds["T_map"] = (("prep", "alpha", "T_index"), tmap, attrs("1", "T of the Delta(R, T) map"))
        ds["Delta_RT"] = (("prep", "alpha", "R_index", "T_index"), drt, attrs(
            "1", "Delta at the best tau and nu21 over the (R, T) map"))

    if direct:
        ds = _direct_variables(ds, direct, P, A)

    # micro aggregates
    if mic:
        tmpl = next((d for d in mic if "Z" in d), None)
        cnt_s = np.zeros((nP, nA), np.int64)
        for d in mic:
            p, a = _pa(d)
            cnt_s[P.index(p), _index(A, a)] = int(d["n_static"].values) if "n_static" in d else 0
        ds["n_static_micro"] = (("prep", "alpha"), cnt_s, attrs("1", "static layers in the micro aggregate"))
        if tmpl is not None:
            for dim in set(MICRO_CURVES.values()):
                if dim in tmpl.coords:
                    ds = ds.assign_coords({dim: (dim, tmpl[dim].values, dict(tmpl[dim].attrs))})
            for name in MICRO_SCALARS + tuple(MICRO_CURVES):
                if name not in tmpl:
                    continue
                da = tmpl[name]
                shape = (nP, nA) + da.shape
                val = np.full(shape, np.nan)
                std = np.full(shape, np.nan)
                for d in mic:
                    if name not in d:
                        continue
                    p, a = _pa(d)
                    i, j = P.index(p), _index(A, a)
                    val[i, j] = d[name].values
                    if f"{name}_std" in d:
                        std[i, j] = d[f"{name}_std"].values
                dims = ("prep", "alpha") + da.dims
                keep = {k: v for k, v in da.attrs.items() if k != "ancillary_variables"}
                ds[name] = (dims, val, dict(keep, ancillary_variables=f"{name}_std"))
                ds[f"{name}_std"] = (dims, std, dict(keep, long_name="standard deviation over "
                                                     f"layers of: {keep.get('long_name', name)}"))

    # alpha_c
    if scans:
        grid = sorted({_key(a) for s in scans for a in s.get("alphas", [])})
        ds = ds.assign_coords(scan_alpha=("scan_alpha", np.array(grid, float), attrs(
            "degree", "tilt angle of the alpha_c scan")))
        ac = np.full(nP, np.nan)
        wd = np.full(nP, np.nan)
        frac = np.full((nP, len(grid)), np.nan)
        nrun = np.full((nP, len(grid)), np.nan)
        for s in scans:
            if s["prep"] not in P:
                continue
            i = P.index(s["prep"])
            ac[i], wd[i] = s["alpha_c"], s["width"]
            for a, f in zip(s.get("alphas", []), s.get("fraction", [])):
                frac[i, _index(grid, a)] = f
            for a, n in zip(s.get("alphas", []), s.get("n_runs", [])):
                nrun[i, _index(grid, a)] = n
        ds["alpha_c"] = ("prep", ac, attrs("degree", "unjamming angle: where the static "
                                           "fraction falls below one half"))
        ds["alpha_c_width"] = ("prep", wd, attrs("degree", "width of the transition"))
        ds["static_fraction"] = (("prep", "scan_alpha"), frac, attrs(
            "1", "fraction of the scan's runs that end static"))
        ds["scan_runs"] = (("prep", "scan_alpha"), nrun, attrs("1", "runs of the scan"))

    # picture layers
    for prefix, pick in (("snap", snapshot), ("slide", sliding)):
        if pick:
            layer_path, micro_path = pick
            pic = _picture_layer(prefix, layer_path, micro_path, "snapshot" if prefix == "snap" else "sliding")
            ds = ds.merge(pic, compat="override", join="outer")
            ds.attrs.update(pic.attrs)

    ds.attrs.update({"title": "summary of the incline study", "scale": str(scale),
                     "n_layers": int((code >= 0).sum()), "n_layers_static": int((code == 1).sum()),
                     "n_layers_flowing": int((code == 0).sum())})
    return stamp(ds, "Summary")



# ============================================================================ modes (issue 18)
# The vibration-mode aggregates (``incline modes-aggregate``) into the summary; called by
# ``incline collect --modes`` (incline.modes.cli). Kept apart from :func:`collect` on purpose.

MODES_SCALARS = ("omega_star", "soft_fraction", "n_zero", "n_negative", "maxwell_count",
                 "n_constraints", "omega_min", "mean_participation_soft",
                 "mean_rotational_soft")


def add_modes(ds: xr.Dataset, aggregates) -> xr.Dataset:
    """``ds`` (a summary) with the Modes aggregates of each (prep, alpha): ``modes_<name>``
    and ``modes_<name>_std`` on (prep, alpha, contact_rule) for the per-layer scalars of
    :data:`MODES_SCALARS`, ``modes_dos`` (and its std) on (prep, alpha, contact_rule,
    omega), ``modes_n_layers`` on (prep, alpha). NaN (0 layers) where a (prep, alpha) has
    no aggregate. Raises ValueError for an aggregate outside the summary's design or on
    another omega grid."""
    aggregates = list(aggregates)
    if not aggregates:
        return ds
    ref = aggregates[0]
    P = [str(p) for p in ds["prep"].values]
    A = ds["alpha"].values.astype(float)
    rules = ref["contact_rule"].values
    nP, nA, nR, nW = len(P), A.size, rules.size, ref.sizes["omega"]
    out = ds.assign_coords(
        contact_rule=("contact_rule", rules, dict(ref["contact_rule"].attrs)),
        omega=("omega", ref["omega"].values, dict(ref["omega"].attrs)))
    vals = {n: np.full((nP, nA, nR), np.nan) for n in MODES_SCALARS}
    stds = {n: np.full((nP, nA, nR), np.nan) for n in MODES_SCALARS}
    dos = np.full((nP, nA, nR, nW), np.nan)
    dos_std = np.full((nP, nA, nR, nW), np.nan)
    n_layers = np.zeros((nP, nA), np.int64)
    for d in aggregates:
        p, a = _pa(d)
        if p not in P:
            raise ValueError(f"modes aggregate of preparation {p!r} outside the summary's {P}")
        if not np.array_equal(d["omega"].values, ref["omega"].values):
            raise ValueError("modes aggregates on different omega grids")
        i, j = P.index(p), _index(A, a)
        for n in MODES_SCALARS:
            vals[n][i, j] = d[n].transpose("contact_rule").values
            stds[n][i, j] = d[f"{n}_std"].transpose("contact_rule").values
        dos[i, j] = d["dos"].transpose("contact_rule", "omega").values
        dos_std[i, j] = d["dos_std"].transpose("contact_rule", "omega").values
        n_layers[i, j] = int(d.attrs.get("n_layers", 0))
    dims = ("prep", "alpha", "contact_rule")
    for n in MODES_SCALARS:
        a = {k: v for k, v in ref[n].attrs.items() if k != "ancillary_variables"}
        out[f"modes_{n}"] = (dims, vals[n], dict(a, ancillary_variables=f"modes_{n}_std"))
        out[f"modes_{n}_std"] = (dims, stds[n], dict(
            a, long_name=f"standard deviation over layers of: {a.get('long_name', n)}"))
    a = {k: v for k, v in ref["dos"].attrs.items() if k != "ancillary_variables"}
    out["modes_dos"] = (dims + ("omega",), dos, dict(a, ancillary_variables="modes_dos_std"))
    out["modes_dos_std"] = (dims + ("omega",), dos_std, dict(
        a, long_name="standard deviation over layers of D(omega)"))
    out["modes_n_layers"] = (("prep", "alpha"), n_layers,
                             attrs("1", "static layers in the modes aggregate"))
    for k in ("omega_0", "soft_omega", "modes_method", "modes_k", "modes_epsilon"):
        if k in ref.attrs:
            out.attrs[k if k.startswith("modes_") else f"modes_{k}"] = ref.attrs[k]
    return out
