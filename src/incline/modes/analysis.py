"""The Modes dataset of one static layer (:func:`analyse_layer`, ``incline modes``) and
its aggregate over the seeds of one (prep, alpha) (:func:`aggregate`, ``incline
modes-aggregate``). Definitions: :mod:`.dynamical`, :mod:`.quantities`, docs/modes.md.
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..io import attrs
from . import defaults, quantities as q
from .dynamical import DynamicalMatrix, InputError
from .spectrum import METHODS, spectrum

PARAMETERS = ("method", "k", "epsilon", "zero_tol", "dos_bin", "dos_max", "n_maps")
PER_RULE = ("n_zero", "n_negative", "n_constraints", "maxwell_count", "omega_star",
            "soft_fraction", "omega_min", "omega_sq_min", "mean_participation_soft",
            "mean_rotational_soft")


def default_parameters() -> dict:
    return dict(method="full", k=defaults.K_LOWEST, epsilon=defaults.EPSILON,
                zero_tol=defaults.ZERO_TOL, dos_bin=defaults.DOS_BIN,
                dos_max=defaults.DOS_MAX, n_maps=defaults.N_MAPS)


def check_parameters(params: dict) -> dict:
    """Defaults filled in; raises InputError naming a parameter outside its range."""
    p = default_parameters()
    unknown = sorted(set(params) - set(p))
    if unknown:
        raise InputError(f"unknown modes parameter(s) {unknown}; known: {sorted(p)}")
    p.update({k: v for k, v in params.items() if v is not None})
    if p["method"] not in METHODS:
        raise InputError(f"method {p['method']!r}: choose one of {list(METHODS)}")
    if int(p["k"]) < 1:
        raise InputError(f"k = {p['k']}: the number of lowest modes must be >= 1")
    if not 0 <= float(p["epsilon"]) < 1:
        raise InputError(f"epsilon = {p['epsilon']} must lie in [0, 1)")
    if not 0 < float(p["zero_tol"]) < 1e-2:
        raise InputError(f"zero_tol = {p['zero_tol']} must lie in (0, 1e-2)")
    if not 0 < float(p["dos_bin"]) < float(p["dos_max"]):
        raise InputError(f"dos_bin = {p['dos_bin']} must lie in (0, dos_max = {p['dos_max']})")
    if int(p["n_maps"]) < 0:
        raise InputError(f"n_maps = {p['n_maps']} must be >= 0")
    return p


def analyse_layer(layer: xr.Dataset, **parameters) -> xr.Dataset:
    """Spectra of the ``sticking`` and ``sliding`` dynamical matrices of one static Layer,
    with per-mode (participation ratio, rotational fraction), per-layer (D(omega), omega*,
    zero and negative modes against the rigidity count, soft-mode fraction) quantities
    and the displacement maps of the lowest non-zero modes. Raises InputError (before any
    eigensolve) for a flowing layer, a layer without contacts or with non-finite fields."""
    p = check_parameters(parameters)
    dm = DynamicalMatrix(layer, epsilon=p["epsilon"])
    n = dm.ndof
    scale = dm.kn                       # kn / <m>, <m> = 1
    w0 = np.sqrt(scale)
    edges = q.dos_edges(p["dos_bin"], p["dos_max"])
    n_modes = n if p["method"] == "full" else min(int(p["k"]), n)
    R = len(defaults.CONTACT_RULES)
    N = layer.sizes["grain"]
    M = int(p["n_maps"])
    out = {k: np.full(R, np.nan) for k in PER_RULE}
    w_all = np.full((R, n_modes), np.nan)
    pr_all = np.full((R, n_modes), np.nan)
    rot_all = np.full((R, n_modes), np.nan)
    dos = np.full((R, edges.size - 1), np.nan)
    maps = np.full((R, M, N, 3), np.nan)
    map_mode = np.full((R, M), -1, np.int64)
    for r, rule in enumerate(defaults.CONTACT_RULES):
        D = dm.matrix(rule)
        w, e = spectrum(D, p["method"], n_modes, defaults.SHIFT * scale)
        w_all[r, :w.size] = w
        pr_all[r, :w.size] = q.participation_ratio(e)
        rot_all[r, :w.size] = q.rotational_fraction(e)
        zero, neg, pos = q.classify(w, scale, p["zero_tol"], defaults.NEGATIVE_TOL)
        omega = np.sqrt(w[pos]) / w0
        top = np.inf if w.size == n else float(np.sqrt(max(w[-1], 0.0)) / w0)
        dos[r] = q.density_of_states(omega, n, edges, top)
        soft = pos & (np.sqrt(np.maximum(w, 0)) / w0 < defaults.SOFT_OMEGA)
        cons = dm.constraints(rule)
        out["n_zero"][r] = zero.sum()
        out["n_negative"][r] = neg.sum()
        out["n_constraints"][r] = cons
        out["maxwell_count"][r] = n - cons
        out["omega_star"][r] = q.omega_star(dos[r], edges, defaults.SMOOTH_BINS,
                                          defaults.DEBYE_FRACTION)
        out["soft_fraction"][r] = soft.sum() / n if top >= defaults.SOFT_OMEGA else np.nan
        out["omega_sq_min"][r] = w[0]
        out["omega_min"][r] = omega[0] if omega.size else np.nan
        if soft.any():
            out["mean_participation_soft"][r] = pr_all[r, :w.size][soft].mean()
            out["mean_rotational_soft"][r] = rot_all[r, :w.size][soft].mean()
        first = np.flatnonzero(pos)[:M]
        map_mode[r, :first.size] = first
        u = dm.displacements(e[:, first])                   # (n, m)
        maps[r, :first.size][:, dm.grain, :] = u.T.reshape(first.size, -1, 3)
    return _dataset(layer, dm, p, edges, w_all, pr_all, rot_all, dos, out, maps, map_mode, w0)


_LONG = {
    "n_zero": ("1", "zero (floppy) modes: |omega^2| <= zero_tol kn/<m>"),
    "n_negative": ("1", "unstable modes: omega^2 < -zero_tol kn/<m>"),
    "n_constraints": ("1", "contact constraints: 2 per contact with a tangential spring, 1 without"),
    "maxwell_count": ("1", "rigidity count 3 N_grains - constraints (a lower bound of n_zero minus states of self-stress)"),
    "omega_star": ("1", "omega* / omega_0: end of the 2D Debye regime (D(omega)/omega below 0.8 of its maximum)"),
    "soft_fraction": ("1", "share of the modes with 0 < omega < soft_omega omega_0"),
    "omega_min": ("1", "lowest positive frequency / omega_0"),
    "omega_sq_min": ("g/<d>", "lowest eigenvalue omega^2"),
    "mean_participation_soft": ("1", "mean participation ratio of the soft modes"),
    "mean_rotational_soft": ("1", "mean rotational fraction of the soft modes"),
}


def _dataset(layer, dm, p, edges, w, pr, rot, dos, out, maps, map_mode, w0):
    rules = np.array(defaults.CONTACT_RULES, dtype=object)
    centres = 0.5 * (edges[1:] + edges[:-1])
    coords = {
        "contact_rule": ("contact_rule", rules, attrs("1", "sticking: every contact as it is; "
                                                     "sliding: no tangential spring on quasi-sliding contacts")),
        "mode": ("mode", np.arange(w.shape[1]), attrs("1", "mode index, ascending omega^2")),
        "omega": ("omega", centres, attrs("1", "frequency / omega_0 (bin centre), omega_0 = sqrt(kn/<m>)")),
        "map": ("map", np.arange(maps.shape[1]), attrs("1", "rank of a mapped mode among the lowest non-zero ones")),
    }
    data = {
        "omega_sq": (("contact_rule", "mode"), w, attrs("g/<d>", "eigenvalue omega^2 of M^-1/2 K M^-1/2, ascending")),
        "participation": (("contact_rule", "mode"), pr, attrs("1", "participation ratio of the mode")),
        "rotational_fraction": (("contact_rule", "mode"), rot, attrs("1", "share of the mode's kinetic energy in rotations")),
        "dos": (("contact_rule", "omega"), dos, attrs("1", "density of states D(omega) per dof, units 1/omega_0 (zero modes excluded)")),
        "omega_bounds": (("omega", "nv"), np.column_stack([edges[:-1], edges[1:]]), attrs("1", "bin edges / omega_0")),
        "map_mode": (("contact_rule", "map"), map_mode, attrs("1", "mode index of the map (-1: none)")),
        "map_ux": (("contact_rule", "map", "grain"), maps[..., 0], attrs("length", "x displacement of the mode (u = M^-1/2 e, |e| = 1; NaN off the matrix)")),
        "map_uy": (("contact_rule", "map", "grain"), maps[..., 1], attrs("length", "y displacement of the mode")),
        "map_phi": (("contact_rule", "map", "grain"), maps[..., 2], attrs("1", "rotation of the mode (radian)")),
        "x": ("grain", layer["x"].values, dict(layer["x"].attrs)),
        "y": ("grain", layer["y"].values, dict(layer["y"].attrs)),
        "radius": ("grain", layer["radius"].values, dict(layer["radius"].attrs)),
        "fixed": ("grain", layer["fixed"].values, dict(layer["fixed"].attrs)),
    }
    for k, v in out.items():
        u, ln = _LONG[k]
        data[k] = ("contact_rule", v, attrs(u, ln))
    ds = xr.Dataset(data, coords=coords)
    a = {k: layer.attrs[k] for k in ("prep", "alpha", "seed", "outcome", "kn", "kt", "mu", "L", "h")
         if k in layer.attrs}
    a.update({f"modes_{k}": v for k, v in p.items()})
    a.update(n_dof=int(dm.ndof), n_grains_matrix=int(dm.grain.size), n_rattlers=dm.n_rattlers,
             n_floating=dm.n_floating, n_contacts=int(dm.live.sum()),
             n_quasi_sliding=int(dm.quasi_sliding.sum()), asymmetry=dm.asymmetry,
             omega_0=float(w0), soft_omega=defaults.SOFT_OMEGA,
             title="vibration modes of a static layer")
    ds.attrs.update(a)
    ds.attrs["kind"] = "Modes"
    return ds


# ---------------------------------------------------------------- aggregation

AGGREGATED = PER_RULE + ("dos",)


def aggregate(datasets) -> xr.Dataset:
    """Mean (``name``), sample standard deviation (``name_std``) and count of layers over
    the Modes datasets of one (prep, alpha): every per-rule scalar and D(omega). Raises
    ValueError when they mix preparations, angles or analysis parameters."""
    datasets = list(datasets)
    if not datasets:
        raise ValueError("nothing to aggregate")
    first = datasets[0]
    for d in datasets[1:]:
        for key in ("prep", "alpha") + tuple(f"modes_{k}" for k in PARAMETERS):
            if str(d.attrs.get(key)) != str(first.attrs.get(key)):
                raise ValueError(f"cannot aggregate Modes datasets of different {key}: "
                                 f"{first.attrs.get(key)!r} and {d.attrs.get(key)!r}")
        if not np.array_equal(d["omega"].values, first["omega"].values):
            raise ValueError("cannot aggregate Modes datasets on different omega grids")
    out = xr.Dataset(coords={c: first[c] for c in ("contact_rule", "omega")})
    for name in AGGREGATED:
        stack = np.stack([d[name].values.astype(float) for d in datasets])
        cnt = np.isfinite(stack).sum(0)
        with np.errstate(invalid="ignore", divide="ignore"):
            mean = np.where(cnt > 0, np.nansum(stack, 0) / np.maximum(cnt, 1), np.nan)
            dev = np.where(np.isfinite(stack), stack - mean, 0.0)
            std = np.where(cnt > 1, np.sqrt((dev ** 2).sum(0) / np.maximum(cnt - 1, 1)), np.nan)
        dims = first[name].dims
        a = dict(first[name].attrs)
        out[name] = (dims, mean, dict(a, ancillary_variables=f"{name}_std {name}_count"))
        out[f"{name}_std"] = (dims, std, dict(a, long_name=f"standard deviation over layers of: {a.get('long_name', name)}"))
        out[f"{name}_count"] = (dims, cnt.astype(np.int64), attrs("1", f"layers with a finite {name}"))
    out["omega_bounds"] = first["omega_bounds"]
    keep = ("prep", "alpha", "kn", "omega_0", "soft_omega") + tuple(f"modes_{k}" for k in PARAMETERS)
    out.attrs.update({k: first.attrs[k] for k in keep if k in first.attrs})
    out.attrs["n_layers"] = len(datasets)
    out.attrs["seeds"] = [int(d.attrs.get("seed", -1)) for d in datasets]
    out.attrs["title"] = "vibration modes aggregated over the static layers of one (prep, alpha)"
    out.attrs["kind"] = "ModesAggregate"
    return out
