"""Aggregation of the Micro datasets of the seeds of one (prep, alpha): :func:`aggregate`.

Every variable of :func:`incline.micro.analyse_layer` (scalars, profiles, PDFs, P(psi),
Fourier coefficients) becomes its mean over the static layers, with ``<name>_std`` (sample
standard deviation over layers, ddof = 1: NaN for a single layer) and ``<name>_count``
(number of layers with a finite value) tied to it by ``ancillary_variables``. Flowing
layers are counted (``n_flowing``) and never averaged; they may be given as the
placeholders of :func:`incline.micro.flowing_placeholder` or as any dataset (a Layer
file, say) whose ``outcome`` attribute is not ``static``.

The fitted curve and the characteristic angles are those of the mean Fourier coefficients
(the fit is linear in them, so the mean curve is the curve of the mean coefficients); the
spread of an angle is the standard deviation over layers of the nearest (modulo 180) lobe
or trough of each layer. Quasi-sliding contact positions are per layer and not aggregated.
"""
from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from ..datasets import stamp
from ..io import attrs
from . import angles
from .analysis import PARAMETERS

_PER_LAYER = {"sliding"}                       # dimensions not aggregated
_COPIED = ("n_bounds", "mobilisation_bounds", "psi_bounds")
_ANGLES = ("psi_lobe", "psi_trough")
_RECOMPUTED = ("P_psi_fit",) + _ANGLES


def _same(values, what):
    vals = list(values)
    first = vals[0]
    for v in vals[1:]:
        equal = (np.isclose(float(v), float(first), rtol=0, atol=1e-9)
                 if isinstance(first, (int, float, np.number)) else v == first)
        if not equal:
            raise ValueError(f"cannot aggregate layers of different {what}: {first!r} and {v!r}")
    return first


def _angle_spread(layers, name, centre):
    """std and count over layers of each layer's angle nearest (mod 180) to ``centre``."""
    std = np.full(centre.size, np.nan)
    count = np.zeros(centre.size, np.int64)
    for j, c in enumerate(centre):
        if not np.isfinite(c):
            continue
        diffs = []
        for d in layers:
            v = d[name].values
            v = v[np.isfinite(v)]
            if v.size:
                dv = np.mod(v - c + 90.0, 180.0) - 90.0
                diffs.append(dv[np.argmin(np.abs(dv))])
        count[j] = len(diffs)
        if len(diffs) > 1:
            std[j] = np.std(diffs, ddof=1)
    return std, count


def aggregate(datasets) -> xr.Dataset:
    """Mean, spread and count over the layers of one (prep, alpha) (module docstring).

    Raises ValueError when the datasets mix preparations, angles, or analysis parameters.
    """
    datasets = list(datasets)
    if not datasets:
        raise ValueError("nothing to aggregate")
    prep = _same((d.attrs.get("prep", "") for d in datasets), "prep")
    alpha = float(_same((float(d.attrs["alpha"]) for d in datasets), "alpha"))
    static = [d for d in datasets if d.attrs.get("outcome") == "static"]
    flowing = [d for d in datasets if d.attrs.get("outcome") != "static"]
    shaped = [d for d in datasets if "Z" in d.data_vars]
    if any("Z" not in d.data_vars for d in static):
        raise ValueError("a static input is not a Micro dataset (run `incline micro` first)")
    for key in PARAMETERS:
        if shaped:
            _same((d.attrs.get(f"micro_{key}") for d in shaped), f"analysis parameter {key}")
    out = xr.Dataset(coords={
        "prep": ((), str(prep), attrs("1", "preparation protocol")),
        "alpha": ((), alpha, attrs("degree", "substrate tilt angle")),
    })
    out["n_layers"] = ((), np.int64(len(datasets)), attrs("1", "number of layers (seeds)"))
    out["n_static"] = ((), np.int64(len(static)), attrs("1", "number of static layers averaged"))
    out["n_flowing"] = ((), np.int64(len(flowing)),
                        attrs("1", "number of layers that did not reach equilibrium "
                              "(counted, not averaged)"))
    out.attrs.update(title="microscopic analysis aggregated over seeds (incline.micro)",
                     prep=str(prep), alpha=alpha,
                     seeds=[int(d.attrs["seed"]) for d in static if "seed" in d.attrs],
                     seeds_flowing=[int(d.attrs["seed"]) for d in flowing if "seed" in d.attrs])
    if not shaped:
        return stamp(out, "MicroAggregate")
    template = shaped[0]
    for key in PARAMETERS:
        out.attrs[f"micro_{key}"] = template.attrs[f"micro_{key}"]
    names = [v for v, da in template.data_vars.items()
             if not (_PER_LAYER & set(da.dims)) and v not in _COPIED + _RECOMPUTED]
    if static:
        stack = xr.concat([d[names].astype(float) for d in static], dim="layer",
                          coords="minimal", compat="override", join="exact")
        with warnings.catch_warnings():     # all-NaN bins (an empty depth bin) stay NaN
            warnings.simplefilter("ignore", RuntimeWarning)
            mean = stack.mean("layer", skipna=True)
            std = stack.std("layer", ddof=1, skipna=True) if len(static) > 1 else mean * np.nan
        count = stack.notnull().sum("layer")
    else:                                   # only flowing layers: the shape, no values
        mean = template[names].astype(float) * np.nan
        std = mean.copy()
        count = mean.notnull().astype(np.int64)
    for v in names:
        da = template[v]
        out[v] = (da.dims, mean[v].values, dict(da.attrs, ancillary_variables=f"{v}_std {v}_count"))
        out[f"{v}_std"] = (da.dims, std[v].values,
                           dict(da.attrs, long_name="standard deviation over layers of: "
                                f"{da.attrs.get('long_name', v)}"))
        out[f"{v}_count"] = (da.dims, count[v].values.astype(np.int64),
                             attrs("1", f"number of layers with a finite value of {v}"))
    for v in _COPIED:
        out[v] = template[v]
    out = out.assign_coords({c: template[c] for c in template.coords if c != "sliding"})
    order = int(template.attrs["micro_order"])
    a, b = out["fourier_a"].values, out["fourier_b"].values
    psi_fit = template["psi_fit"].values
    fit = angles.fourier_curve(psi_fit, a, b, order)        # NaN coefficients give NaN
    out["P_psi_fit"] = ("psi_fit", fit, dict(template["P_psi_fit"].attrs,
                                             long_name="Fourier fit of P(psi) with the mean "
                                                       "coefficients"))
    lobes, troughs = angles.characteristic_angles(a, b, order)
    for name, val in zip(_ANGLES, (lobes, troughs)):
        da = template[name]
        out[name] = (da.dims, val, dict(da.attrs, ancillary_variables=f"{name}_std {name}_count"))
        s, c = _angle_spread(static, name, val)
        out[f"{name}_std"] = (da.dims, s, attrs("degree", f"standard deviation over layers of "
                                                f"the nearest {name[4:]} (modulo 180)"))
        out[f"{name}_count"] = (da.dims, c, attrs("1", f"number of layers with a {name[4:]}"))
    return stamp(out, "MicroAggregate")

