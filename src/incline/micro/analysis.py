"""Microscopic analysis of one static layer: :func:`analyse_layer` (Layer -> Micro dataset).

Definitions (docs/micro.md has the reasons):

- Bulk: the mobile grains whose centre lies at a height
  ``y_base + band_bottom <= y <= y_surface - band_top`` (``y_base = y_surface - h``); the
  bulk packing fraction is the exact solid area fraction of that slab. Bulk contact
  statistics (mobilisation, P(psi)) are over the contacts of the bulk grains, each contact
  weighted by the number (1 or 2) of its grains in the bulk: the average over the bulk
  grains of the contacts each one sees, the same population as ``Z`` (the weights add up
  to ``Z`` times the number of bulk grains), and free of any dependence on where contact
  points fall relative to the band edges.
- ``Z``: mean number of contacts (``fn > 0``, with mobile or substrate grains) of the bulk
  grains. ``Z_profile(n)``: the same per depth bin (grain centres), ``phi_profile(n)``: the
  exact solid fraction of each depth slab; depth bins on ``n / h`` in [0, 1].
- ``Z_star``: ``Z`` after removing the grains that carry only their own weight
  (:func:`incline.micro.network.own_weight_grains`) and all their contacts;
  ``frac_own_weight``: the fraction of bulk grains removed.
- Mobilisation ``|ft| / (mu fn)`` of the bulk contacts (weighted as above): mean and PDF
  on [0, 1].
- Quasi-sliding contacts: mobilisation ``>= 1 - epsilon``, over the whole layer.
- ``S = (2 n_c - n_s) / (3 N)`` over the whole layer: ``N`` mobile grains (3 equilibrium
  equations each; the substrate has none), ``n_c`` network contacts (every contact with at
  least one mobile grain, substrate contacts included: 2 force unknowns each), ``n_s`` the
  quasi-sliding ones among them (``ft = +-mu fn`` leaves one unknown). ``S_bulk`` shares
  each contact equally among its mobile grains and sums the shares of the bulk grains.
- P(psi), its Fourier fit and characteristic angles: bulk contacts, see
  :mod:`incline.micro.angles`.
- Rolling resistance (a layer with ``rolling_friction`` mu_r > 0; docs/micro.md): each
  contact has a third unknown, its rolling moment M, so ``S = (3 n_c - n_s - n_r) / (3 N)``
  with ``n_r`` the rolling-limited contacts (rolling mobilisation ``|M| / (mu_r R_eff fn)
  >= 1 - epsilon``: M = +-mu_r R_eff fn leaves one unknown), and ``S_bulk`` alike. The
  friction mobilisation is unchanged; the rolling mobilisation's bulk mean and ``n_r``,
  ``n_r_bulk`` are added (``rolling_mobilisation_mean``), and only for such layers.

A flowing layer is refused (ValueError); :func:`flowing_placeholder` gives the all-NaN
dataset of the same shape that the aggregation counts without averaging.
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..contact_law import beyond_cone, on_cone
from ..datasets import stamp
from ..io import attrs
from ..parameters import check as check_parameter
from ..layer import validate_layer
from . import angles, defaults
from .network import (Network, contact_points, coordination, mobilisation, network_from_layer,
                      own_weight_grains, rolling_mobilisation, slab_packing_fraction)

PARAMETERS = ("band_bottom", "band_top", "epsilon", "profile_bins", "mobilisation_bins",
              "psi_bins", "order", "own_weight_tol")
LAYER_ATTRS = ("prep", "alpha", "seed", "mu", "kn", "kt", "L", "h", "y_surface", "y_base",
               "rolling_friction")   # the last only in layers with rolling resistance


def default_parameters() -> dict:
    return dict(band_bottom=defaults.BAND_BOTTOM, band_top=defaults.BAND_TOP,
                epsilon=defaults.EPSILON, profile_bins=defaults.PROFILE_BINS,
                mobilisation_bins=defaults.MOBILISATION_BINS, psi_bins=defaults.PSI_BINS,
                order=defaults.FOURIER_ORDER, own_weight_tol=defaults.OWN_WEIGHT_TOL)


def _check_parameters(p: dict) -> dict:
    unknown = set(p) - set(PARAMETERS)
    if unknown:
        raise ValueError(f"unknown parameters {sorted(unknown)}")
    out = default_parameters()
    out.update({k: v for k, v in p.items() if v is not None})
    if out["band_bottom"] < 0 or out["band_top"] < 0:
        raise ValueError("bulk bands must be >= 0 (in <d>)")
    check_parameter("epsilon", out["epsilon"])
    for k in ("profile_bins", "mobilisation_bins", "psi_bins"):
        if int(out[k]) != out[k] or out[k] < 1:
            raise ValueError(f"{k} must be a positive integer, got {out[k]}")
        out[k] = int(out[k])
    if int(out["order"]) != out["order"]:
        raise ValueError(f"Fourier order must be an even integer >= 2, got {out['order']}")
    out["order"] = int(out["order"])
    angles.harmonics(out["order"])
    if out["own_weight_tol"] < 0:
        raise ValueError("own_weight_tol must be >= 0")
    return out


def analyse_layer(layer: xr.Dataset, **parameters) -> xr.Dataset:
    """Microscopic quantities of one static Layer dataset (module docstring).

    Parameters (keywords, defaults in :mod:`incline.micro.defaults`): ``band_bottom``,
    ``band_top`` (bulk bands, <d>), ``epsilon`` (quasi-sliding threshold),
    ``profile_bins``, ``mobilisation_bins``, ``psi_bins``, ``order`` (even, highest multiple
    of psi in the Fourier fit), ``own_weight_tol`` (fraction of a grain's weight).

    Raises ValueError for a flowing layer, an inconsistent contact list, or a contact whose
    mobilisation exceeds 1 by more than ``defaults.MOBILISATION_TOL``.
    """
    validate_layer(layer, require_static=True)
    p = _check_parameters(parameters)
    net = network_from_layer(layer)
    res = _compute(net, p)
    return _to_dataset(res, p, layer.attrs, outcome="static")


def flowing_placeholder(layer: xr.Dataset, **parameters) -> xr.Dataset:
    """The Micro dataset of a layer that did not reach equilibrium: same variables, all NaN
    (counts 0), ``outcome`` copied from the layer. The aggregation counts it, never averages
    it."""
    validate_layer(layer)
    if layer.attrs["outcome"] == "static":
        raise ValueError("flowing_placeholder is for layers that are not static")
    p = _check_parameters(parameters)
    return _to_dataset(_nan_results(p), p, layer.attrs, outcome=str(layer.attrs["outcome"]))


def _bulk_limits(net: Network, p):
    return net.y_base + p["band_bottom"], net.y_surface - p["band_top"]


def _compute(net: Network, p) -> dict:
    mob = net.mobile
    mobil = mobilisation(net)
    over = beyond_cone(net.fn, net.ft, net.mu, defaults.MOBILISATION_TOL)
    if np.any(over):
        c = int(net.index[np.argmax(mobil)])
        raise ValueError(f"{int(over.sum())} contact(s) exceed the Coulomb limit by more than "
                         f"{defaults.MOBILISATION_TOL} (worst: contact {c}, |ft|/(mu fn) = "
                         f"{mobil.max():.6g}): not a static layer")
    y_lo, y_hi = _bulk_limits(net, p)
    bulk_g = mob & (net.y >= y_lo) & (net.y <= y_hi)
    tc, yc = contact_points(net)
    w = bulk_g[net.ci].astype(float) + bulk_g[net.cj]     # bulk grains of each contact
    bulk_c = w > 0
    sliding = on_cone(net.fn, net.ft, net.mu, p["epsilon"])     # quasi-sliding (fn > 0)
    res = {}

    # packing fraction and coordination
    res["phi"] = float(slab_packing_fraction(net, [y_lo, y_hi])[0]) if y_hi > y_lo else np.nan
    z = coordination(net)
    nb = int(bulk_g.sum())
    res["n_grains"] = int(mob.sum())
    res["n_bulk"] = nb
    res["Z"] = z[bulk_g].mean() if nb else np.nan

    # own-weight grains and Z*
    ow = own_weight_grains(net, p["own_weight_tol"])
    kept = ~ow
    zs = coordination(net, keep=kept)
    kb = bulk_g & kept
    res["n_own_weight"] = int((ow & bulk_g).sum())
    res["frac_own_weight"] = res["n_own_weight"] / nb if nb else np.nan
    res["n_bulk_star"] = int(kb.sum())
    res["Z_star"] = zs[kb].mean() if kb.any() else np.nan

    # profiles against depth (units of h)
    e = np.linspace(0.0, 1.0, p["profile_bins"] + 1)
    res["n_edges"] = e
    y_edges = net.y_surface - e[::-1] * net.h            # ascending heights
    res["phi_profile"] = slab_packing_fraction(net, y_edges)[::-1]
    dn = net.depth(net.y[mob]) / net.h
    inside = (dn >= 0.0) & (dn <= 1.0)
    kbin = np.clip(np.floor(dn * p["profile_bins"]), 0, p["profile_bins"] - 1).astype(np.int64)
    cnt = np.bincount(kbin[inside], minlength=p["profile_bins"])
    zsum = np.bincount(kbin[inside], weights=z[mob][inside], minlength=p["profile_bins"])
    with np.errstate(invalid="ignore", divide="ignore"):
        res["Z_profile"] = np.where(cnt > 0, zsum / np.maximum(cnt, 1), np.nan)
    res["grains_profile"] = cnt

    # mobilisation (bulk contacts)
    mb, wb = mobil[bulk_c], w[bulk_c]
    res["n_c_bulk"] = int(bulk_c.sum())
    res["mobilisation_mean"] = np.sum(wb * mb) / wb.sum() if mb.size else np.nan
    nbins = p["mobilisation_bins"]
    if mb.size:
        k = np.minimum((mb * nbins).astype(np.int64), nbins - 1)   # (1, 1 + tol] -> last bin
        res["mobilisation_pdf"] = np.bincount(k, weights=wb, minlength=nbins) * nbins / wb.sum()
    else:
        res["mobilisation_pdf"] = np.full(nbins, np.nan)

    # quasi-sliding contacts and redundancy
    res["n_c"] = int(net.ci.size)
    res["n_s"] = int(sliding.sum())
    res["n_s_bulk"] = int((sliding & bulk_c).sum())
    N = res["n_grains"]
    share = w / (mob[net.ci].astype(float) + mob[net.cj])   # bulk share of each contact
    if net.rolling:     # a third unknown per contact, lost at the rolling limit
        rmob = rolling_mobilisation(net)
        if np.any(rmob > 1.0 + defaults.MOBILISATION_TOL):
            raise ValueError(f"{int(np.sum(rmob > 1.0 + defaults.MOBILISATION_TOL))} contact(s) "
                             f"exceed the rolling limit by more than {defaults.MOBILISATION_TOL}"
                             f" (|M|/(mu_r R_eff fn) = {rmob.max():.6g}): not a static layer")
        rlim = rmob >= 1.0 - p["epsilon"]
        res["n_r"] = int(rlim.sum())
        res["n_r_bulk"] = int((rlim & bulk_c).sum())
        res["rolling_mobilisation_mean"] = (np.sum(wb * rmob[bulk_c]) / wb.sum() if mb.size
                                            else np.nan)
        res["S"] = (3 * res["n_c"] - res["n_s"] - res["n_r"]) / (3 * N) if N else np.nan
        res["S_bulk"] = (float(np.sum(share * (3.0 - sliding - rlim)) / (3 * nb)) if nb
                         else np.nan)
    else:
        res["S"] = (2 * res["n_c"] - res["n_s"]) / (3 * N) if N else np.nan
        res["S_bulk"] = float(np.sum(share * (2.0 - sliding)) / (3 * nb)) if nb else np.nan
    res["sliding_t"] = tc[sliding]
    res["sliding_n"] = net.depth(yc[sliding])
    res["sliding_mobilisation"] = mobil[sliding]
    res["sliding_contact"] = net.index[sliding]
    res["sliding_psi"] = angles.contact_angle(net.nx[sliding], net.ny[sliding])

    # contact angles (bulk contacts)
    psi = angles.contact_angle(net.nx[bulk_c], net.ny[bulk_c])
    res["P_psi"] = angles.angle_histogram(psi, p["psi_bins"], weights=w[bulk_c])
    a, b = angles.fourier_coefficients(psi, p["order"], weights=w[bulk_c])
    res["fourier_a"], res["fourier_b"] = a, b
    lobes, troughs = angles.characteristic_angles(a, b, p["order"])
    res["psi_lobe"], res["psi_trough"] = lobes, troughs
    return res


def _nan_results(p) -> dict:
    nk = angles.harmonics(p["order"]).size
    nan = np.nan
    res = dict(phi=nan, n_grains=0, n_bulk=0, Z=nan, n_own_weight=0, frac_own_weight=nan,
               n_bulk_star=0, Z_star=nan, n_c_bulk=0, mobilisation_mean=nan, n_c=0, n_s=0,
               n_s_bulk=0, S=nan, S_bulk=nan)
    res["n_edges"] = np.linspace(0.0, 1.0, p["profile_bins"] + 1)
    for k in ("phi_profile", "Z_profile"):
        res[k] = np.full(p["profile_bins"], nan)
    res["grains_profile"] = np.zeros(p["profile_bins"], np.int64)
    res["mobilisation_pdf"] = np.full(p["mobilisation_bins"], nan)
    for k in ("sliding_t", "sliding_n", "sliding_mobilisation"):
        res[k] = np.zeros(0)
    res["sliding_contact"] = np.zeros(0, np.int64)
    res["sliding_psi"] = np.zeros(0)
    res["P_psi"] = np.full(p["psi_bins"], nan)
    res["fourier_a"] = np.full(nk, nan)
    res["fourier_b"] = np.full(nk, nan)
    res["psi_lobe"] = np.full(2, nan)
    res["psi_trough"] = np.full(2, nan)
    return res


COUNTS = ("n_s", "n_s_bulk", "n_c", "n_c_bulk", "n_grains", "n_bulk", "n_bulk_star",
          "n_own_weight", "grains_profile", "sliding_contact")
# (name, dimension or None, units, long_name) of the variables, in output order
VARIABLES = [
    ("Z", None, "1", "coordination number of the bulk grains"),
    ("Z_star", None, "1", "coordination number of the bulk without the grains that carry "
                          "only their own weight"),
    ("phi", None, "1", "packing fraction of the bulk"),
    ("S", None, "1", "redundancy factor (2 n_c - n_s) / (3 N) of the layer"),
    ("S_bulk", None, "1", "redundancy factor of the bulk grains (contacts shared among their "
                          "mobile grains)"),
    ("mobilisation_mean", None, "1", "mean friction mobilisation |ft| / (mu fn) of the bulk "
                                     "contacts"),
    ("frac_own_weight", None, "1", "fraction of bulk grains that carry only their own weight"),
    ("n_s", None, "1", "number of quasi-sliding contacts in the layer"),
    ("n_s_bulk", None, "1", "number of quasi-sliding contacts with at least one bulk grain"),
    ("n_c", None, "1", "number of contacts with at least one mobile grain"),
    ("n_c_bulk", None, "1", "number of contacts with at least one bulk grain"),
    ("n_grains", None, "1", "number of mobile grains"),
    ("n_bulk", None, "1", "number of mobile grains in the bulk"),
    ("n_bulk_star", None, "1", "number of bulk grains left after removing those that carry "
                               "only their own weight"),
    ("n_own_weight", None, "1", "number of bulk grains that carry only their own weight"),
    ("phi_profile", "n", "1", "packing fraction against depth"),
    ("Z_profile", "n", "1", "coordination number of the mobile grains against depth"),
    ("grains_profile", "n", "1", "number of mobile grain centres in the depth bin"),
    ("mobilisation_pdf", "mobilisation", "1", "probability density of the friction "
     "mobilisation of the bulk contacts (last bin includes (1, 1 + tol])"),
    ("sliding_t", "sliding", "length", "position along the slope of a quasi-sliding contact, "
                                      "in [0, L)"),
    ("sliding_n", "sliding", "length", "depth below the free surface of a quasi-sliding contact"),
    ("sliding_mobilisation", "sliding", "1", "friction mobilisation of a quasi-sliding contact"),
    ("sliding_contact", "sliding", "1", "index of a quasi-sliding contact in the layer's "
                                        "contact list"),
    ("sliding_psi", "sliding", "degree", "normal angle psi of a quasi-sliding contact"),
    ("P_psi", "psi", "degree-1", "probability density of the contact-normal angle psi of the "
                                 "bulk contacts"),
    ("fourier_a", "harmonic", "1", "cosine coefficient a_k of the Fourier fit of P(psi)"),
    ("fourier_b", "harmonic", "1", "sine coefficient b_k of the Fourier fit of P(psi)"),
    ("P_psi_fit", "psi_fit", "degree-1", "Fourier fit of P(psi)"),
    ("psi_lobe", "lobe", "degree", "direction of a lobe (local maximum) of the fitted P(psi), "
                                   "from +n towards +t, in [0, 180)"),
    ("psi_trough", "trough", "degree", "direction of a trough (local minimum between lobes) of "
                                       "the fitted P(psi), from +n towards +t, in [0, 180)"),
]


# rolling resistance only (layers with rolling_friction > 0); S and S_bulk then count the
# rolling moments: (3 n_c - n_s - n_r) / (3 N)
ROLLING_VARIABLES = [
    ("n_r", None, "1", "number of rolling-limited contacts (|M| >= (1 - epsilon) mu_r R_eff fn) "
                       "in the layer"),
    ("n_r_bulk", None, "1", "number of rolling-limited contacts with at least one bulk grain"),
    ("rolling_mobilisation_mean", None, "1", "mean rolling mobilisation |M| / (mu_r R_eff fn) "
                                             "of the bulk contacts"),
]
COUNTS += ("n_r", "n_r_bulk")


def _bounds(edges):
    return np.stack([edges[:-1], edges[1:]], axis=1)


def _to_dataset(res: dict, p: dict, layer_attrs: dict, outcome: str) -> xr.Dataset:
    e = res["n_edges"]
    m_edges = np.linspace(0.0, 1.0, p["mobilisation_bins"] + 1)
    psi_c, psi_e = angles.psi_bins(p["psi_bins"])
    psi_fit = np.arange(defaults.PSI_FIT_POINTS) * (180.0 / defaults.PSI_FIT_POINTS)
    res = dict(res, P_psi_fit=angles.fourier_curve(psi_fit, res["fourier_a"], res["fourier_b"],
                                                   p["order"]))
    coords = {
        "n": ("n", 0.5 * (e[:-1] + e[1:]),
              attrs("1", "depth below the free surface in units of h (bin centre)",
                    bounds="n_bounds")),
        "mobilisation": ("mobilisation", 0.5 * (m_edges[:-1] + m_edges[1:]),
                         attrs("1", "friction mobilisation |ft| / (mu fn) (bin centre)",
                               bounds="mobilisation_bounds")),
        "psi": ("psi", psi_c, attrs("degree", "contact-normal angle from +n towards +t, "
                                    "modulo 180 (bin centre)", bounds="psi_bounds")),
        "psi_fit": ("psi_fit", psi_fit, attrs("degree", "contact-normal angle from +n towards "
                                              "+t, modulo 180")),
        "harmonic": ("harmonic", angles.harmonics(p["order"]),
                     attrs("1", "multiple k of psi in the Fourier fit")),
        "lobe": ("lobe", np.arange(1, 3), attrs("1", "lobe number (ascending psi)")),
        "trough": ("trough", np.arange(1, 3), attrs("1", "trough number (ascending psi)")),
    }
    data = {}
    for name, dim, units, long_name in VARIABLES + (ROLLING_VARIABLES if "n_r" in res else []):
        value = np.asarray(res[name], np.int64 if name in COUNTS else float)
        data[name] = ((dim,) if dim else (), value, attrs(units, long_name))
    if "n_r" in res:
        data["S"][2]["long_name"] = ("redundancy factor (3 n_c - n_s - n_r) / (3 N) of the layer "
                                     "(rolling resistance: 3 unknowns per contact)")
    data["n_bounds"] = (("n", "nv"), _bounds(e), attrs("1", "depth bin bounds in units of h"))
    data["mobilisation_bounds"] = (("mobilisation", "nv"), _bounds(m_edges),
                                   attrs("1", "mobilisation bin bounds"))
    data["psi_bounds"] = (("psi", "nv"), _bounds(psi_e),
                          attrs("degree", "contact-angle bin bounds (the first wraps around 0)"))
    ds = xr.Dataset(data, coords=coords)
    ds.attrs["title"] = "microscopic analysis of a static layer (incline.micro)"
    for key in LAYER_ATTRS:
        if key in layer_attrs:
            ds.attrs[key] = layer_attrs[key]
    ds.attrs["outcome"] = outcome
    for key in PARAMETERS:
        ds.attrs[f"micro_{key}"] = p[key]
    return stamp(ds, "Micro")
