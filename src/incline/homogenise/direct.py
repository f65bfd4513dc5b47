"""Datasets of the direct elastic tensor: one per static layer, and their aggregate per
(prep, alpha) with a bootstrap over layers.

Per layer (:func:`layer_dataset`): ``C(voigt_i, voigt_j)`` the tangent stiffness of the bulk
window (:mod:`.tangent`), Voigt order ``(nn, tt, tn)`` with engineering shear, tension
positive, units of <m> g / <d>; its orthotropic numbers ``tau``, ``R``, ``T``, ``nu21``,
``nu12``, ``G_over_E1``, ``E2_over_E1`` (:func:`incline.elastic.tensor.orthotropic_from_stiffness`)
and ``En_over_Et``, the ratio of the Young moduli along n and along t (a measure of the
two-fold anisotropy that stays defined where E2/E1 -> 1 and tau does not).

Aggregate (:func:`aggregate`): the same numbers of the mean tensor over layers (each
tensor divided by its layer's mean normal stiffness ``(C_nn,nn + C_tt,tt) / 2`` first, so
that a stiffer layer does not weigh more), ``<name>_stderr`` from ``n_boot`` resamples of
the layers with replacement (seeded; NaN with a single layer), tau unwrapped around its
value, and the per-layer values ``<name>_layer(layer)``.
"""
from __future__ import annotations

from ..parameters import PARAMETERS

import numpy as np
import xarray as xr

from ..elastic.tensor import directional_modulus, orthotropic_from_stiffness
from ..io import attrs
from .tangent import MARGIN, WINDOW, layer_stiffness_nt

VOIGT = ("nn", "tt", "tn")
NUMBERS = ("tau", "R", "T", "nu21", "nu12", "G_over_E1", "E2_over_E1", "En_over_Et")
_META = {
    "tau": ("degree", "orthotropic angle from +n to the stiff axis (direct tensor)"),
    "R": ("1", "R = E2 (1/G - nu12/E1 - nu21/E2)/2 (direct tensor)"),
    "T": ("1", "T = E2/E1 (direct tensor)"),
    "nu21": ("1", "Poisson coefficient nu21 (direct tensor)"),
    "nu12": ("1", "Poisson coefficient nu12 (direct tensor)"),
    "G_over_E1": ("1", "shear modulus over stiff Young modulus G/E1 (direct tensor)"),
    "E2_over_E1": ("1", "soft over stiff Young modulus E2/E1 (direct tensor)"),
    "En_over_Et": ("1", "Young modulus along n over Young modulus along t (direct tensor)"),
}
N_BOOT = PARAMETERS["n_boot"].default   # bootstrap resamples over layers
KIND = "ElasticDirectAggregate"   # the kind by which incline collect recognises it


def numbers(C) -> dict:
    """The orthotropic numbers and En/Et of a Voigt stiffness (nn, tt, tn)."""
    r = orthotropic_from_stiffness(C)
    En, Et = directional_modulus(C, [0.0, 90.0])
    r["En_over_Et"] = float(En / Et)
    return r


def _coords():
    return {"voigt_i": ("voigt_i", list(VOIGT), {"long_name": "stress component (Voigt)"}),
            "voigt_j": ("voigt_j", list(VOIGT), {"long_name": "strain component (Voigt, "
                                                               "engineering shear)"})}


def layer_dataset(layer: xr.Dataset, *, window=WINDOW, margin=MARGIN) -> xr.Dataset:
    """The direct tensor of one layer (module docstring); a layer that is not static, or
    too thin for a measured band of at least 1 <d> between the window's margins, gives NaN
    numbers and says so in ``direct_status`` (``ok``, ``not_static``, ``too_thin``)."""
    out = xr.Dataset(coords=_coords())
    keep = {k: layer.attrs[k] for k in ("prep", "alpha", "seed", "h", "L", "outcome")
            if k in layer.attrs}
    static = layer.attrs.get("outcome") == "static"
    h = float(layer.attrs.get("h", np.nan))
    band = (float(window[1]) * h - margin) - (float(window[0]) * h + margin)
    status = "not_static" if not static else ("too_thin" if not band >= 1.0 else "ok")
    if status == "ok":
        C, info = layer_stiffness_nt(layer, window=window, margin=margin)
        r = numbers(C)
    else:   # no tensor: NaN numbers, the reason recorded (left out of the aggregate)
        C, info, r = np.full((3, 3), np.nan), {}, {k: np.nan for k in NUMBERS}
    out["C"] = (("voigt_i", "voigt_j"), C, attrs(
        "stress", "tangent stiffness of the bulk window, (nn, tt, tn) Voigt with engineering "
                  "shear, tension positive"))
    for k in NUMBERS:
        out[k] = ((), float(r[k]), attrs(*_META[k]))
    out["coupling"] = ((), float(r.get("coupling", np.nan)), attrs(
        "1", "shear-normal coupling left at tau, relative to the compliance (0: orthotropic)"))
    out["asymmetry"] = ((), float(r.get("asymmetry", np.nan)), attrs(
        "1", "|C - C^T| / |C| (prestress and sliding contacts)"))
    out.attrs.update(keep)
    out.attrs.update({"title": "direct elastic tensor of a static layer",
                      "window_over_h": list(map(float, window)), "margin": float(margin)})
    for k, v in info.items():
        out.attrs[f"direct_{k}"] = v
    out.attrs["direct_status"] = status
    out.attrs["kind"] = "ElasticDirect"
    return out


def _unwrap_tau(tau, ref):
    return ref + (np.asarray(tau) - ref + 90.0) % 180.0 - 90.0


def aggregate(dsets, *, n_boot=N_BOOT, seed=0) -> xr.Dataset:
    """The aggregate of per-layer datasets of one (prep, alpha) (module docstring)."""
    dsets = list(dsets)
    if not dsets:
        raise ValueError("no direct-tensor dataset given")
    use = [d for d in dsets if d.attrs.get("outcome") == "static"
           and np.all(np.isfinite(d["C"].values))]
    out = xr.Dataset(coords=_coords())
    out.attrs.update({k: dsets[0].attrs[k] for k in ("prep", "alpha") if k in dsets[0].attrs})
    out.attrs.update({"title": "direct elastic tensor, aggregate over layers", "kind": KIND,
                      "n_layers": len(use), "n_files": len(dsets), "n_boot": int(n_boot),
                      "boot_seed": int(seed)})
    if not use:
        for k in NUMBERS:
            out[k] = ((), np.nan, attrs(*_META[k]))
            out[f"{k}_stderr"] = ((), np.nan, attrs(_META[k][0], f"standard error of {k}"))
        return out
    Cs = np.array([d["C"].values for d in use])
    scale = 0.5 * (Cs[:, 0, 0] + Cs[:, 1, 1])
    Cn = Cs / scale[:, None, None]
    best = numbers(Cn.mean(axis=0))
    rng = np.random.default_rng(seed)
    boot = []
    if len(use) > 1:
        for _ in range(n_boot):
            pick = rng.integers(0, len(use), len(use))
            r = numbers(Cn[pick].mean(axis=0))
            boot.append([r[k] for k in NUMBERS])
    boot = np.array(boot).reshape(-1, len(NUMBERS))
    if boot.size:
        boot[:, 0] = _unwrap_tau(boot[:, 0], best["tau"])
    se = boot.std(axis=0, ddof=1) if boot.shape[0] >= 2 else np.full(len(NUMBERS), np.nan)
    out["C"] = (("voigt_i", "voigt_j"), Cs.mean(axis=0), attrs(
        "stress", "mean tangent stiffness over layers (Voigt nn, tt, tn, engineering shear)"))
    out = out.assign_coords(layer=("layer", np.arange(len(use)), attrs("1", "layer index")))
    out["seed_of_layer"] = (("layer",), np.array([int(d.attrs.get("seed", -1)) for d in use]),
                            attrs("1", "seed of each layer"))
    for k, key in enumerate(NUMBERS):
        out[key] = ((), float(best[key]), attrs(*_META[key], ancillary_variables=f"{key}_stderr"))
        out[f"{key}_stderr"] = ((), float(se[k]), attrs(
            _META[key][0], f"standard error of {key}: bootstrap over layers, {boot.shape[0]} resamples"))
        out[f"{key}_layer"] = (("layer",), np.array([float(d[key].values) for d in use]),
                               attrs(_META[key][0], f"{key} of each layer's own tensor"))
    return out
