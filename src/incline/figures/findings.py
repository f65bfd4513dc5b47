"""The study's measured numbers beside which the paper's findings are judged
(docs/results.md), from the summary dataset alone: ``incline table SUMMARY --outdir DIR`` writes
them to ``DIR/findings.md`` beside table 1 (rule ``table1``, ``make figures``).

Every number comes with its standard error:
- layer numbers (``layer_phi_bulk``, ``layer_h``): mean over the static layers of the
  preparation (all its angles, or one angle), standard error = the layers' sample standard
  deviation (ddof = 1) / sqrt(n);
- contact-network numbers (``Z``, ``Z_star``, ``S``, ``mobilisation_mean``, ...): the micro
  aggregate's mean over layers and its standard deviation over layers, se = std / sqrt(n)
  with n the static layers of the aggregate (``n_static_micro``);
- fit values: the bootstrap standard error over layers (``<name>_stderr``);
- slopes against alpha: weighted least squares of the per-angle means (weights 1 / se^2;
  where an se is missing or zero, unweighted), with the slope's standard error.
Angles in degrees; ``alpha / alpha_c`` with the summary's own alpha_c of the preparation.
"""
from __future__ import annotations

import math

import numpy as np

from ..stats import mean_se

LAYER_NUMBERS = (("phi_bulk", "phi (bulk)"), ("h", "h (<d>)"))
MICRO_NUMBERS = (("Z", "Z"), ("Z_star", "Z*"), ("frac_own_weight", "removed (own weight)"),
                 ("S", "S"), ("S_bulk", "S (bulk)"), ("mobilisation_mean", "<M>"))
FIT_NUMBERS = (("tau", "tau (deg)"), ("G_over_E1", "G/E1"), ("E2_over_E1", "E2/E1"),
               ("nu21", "nu21"))
DIRECT_NUMBERS = (("tau_direct", "tau direct (deg)"), ("G_over_E1_direct", "G/E1 direct"),
                  ("E2_over_E1_direct", "E2/E1 direct"))


def _fmt(v, e=None, digits=3) -> str:
    if v is None or not np.isfinite(v):
        return "-"
    if e is None or not np.isfinite(e):
        return f"{v:.{digits}g}"
    return f"{v:.{digits}g} ± {e:.2g}"


def layer_stat(ds, name, i, j=None) -> tuple[float, float, int]:
    """(mean, standard error, n) of ``layer_<name>`` over the static layers of preparation
    index ``i`` (all angles, or angle index ``j``)."""
    if f"layer_{name}" not in ds:
        return math.nan, math.nan, 0
    v = ds[f"layer_{name}"].values[i]
    code = ds["layer_outcome"].values[i]
    if j is not None:
        v, code = v[j : j + 1], code[j : j + 1]
    x = v[(code == 1) & np.isfinite(v)]
    return (*mean_se(x), int(x.size))


def micro_stat(ds, name, i, j) -> tuple[float, float]:
    """(mean over layers, standard error) of the micro aggregate's scalar ``name``."""
    if name not in ds or "n_static_micro" not in ds:
        return math.nan, math.nan
    n = int(ds["n_static_micro"].values[i, j])
    v = float(ds[name].values[i, j])
    s = float(ds[f"{name}_std"].values[i, j]) if f"{name}_std" in ds else math.nan
    return v, (s / math.sqrt(n) if n > 0 and np.isfinite(s) else math.nan)


def fit_stat(ds, name, i, j) -> tuple[float, float]:
    """(value, standard error) of a fit or direct-tensor scalar at (prep i, alpha j)."""
    if name not in ds:
        return math.nan, math.nan
    v = float(ds[name].values[i, j])
    e = f"{name}_stderr"
    return v, (float(ds[e].values[i, j]) if e in ds else math.nan)


def slope(x, y, se) -> tuple[float, float]:
    """(slope, its standard error) of y against x by weighted least squares (weights
    1/se^2 where every se is finite and positive, else unweighted with the residual
    variance); NaN with fewer than 3 points."""
    x, y, se = map(lambda a: np.asarray(a, float), (x, y, se))
    ok = np.isfinite(x) & np.isfinite(y)
    x, y, se = x[ok], y[ok], se[ok]
    if x.size < 3:
        return math.nan, math.nan
    weighted = bool(np.all(np.isfinite(se) & (se > 0)))
    w = 1.0 / se**2 if weighted else np.ones_like(x)
    A = np.stack([np.ones_like(x), x], axis=1)
    cov = np.linalg.inv(A.T @ (A * w[:, None]))
    beta = cov @ (A.T @ (w * y))
    if not weighted:
        r = y - A @ beta
        cov = cov * float(r @ r) / (x.size - 2)
    return float(beta[1]), float(math.sqrt(cov[1, 1]))


def _alpha_c(ds, i) -> float:
    return float(ds["alpha_c"].values[i]) if "alpha_c" in ds else math.nan


def _static_angles(ds, i) -> list[int]:
    n = ds["n_static"].values[i] if "n_static" in ds else np.zeros(ds.sizes["alpha"])
    return [j for j in range(ds.sizes["alpha"]) if n[j] > 0]


def per_prep_rows(ds) -> list[list[str]]:
    """One row per preparation: alpha_c and its width, phi and h over all static layers,
    and the slopes of phi, Z, Z*, the removed fraction and S against alpha (per 10 deg)."""
    rows = []
    A = ds["alpha"].values.astype(float)
    for i, p in enumerate(ds["prep"].values):
        js = _static_angles(ds, i)
        ac = _alpha_c(ds, i)
        wd = float(ds["alpha_c_width"].values[i]) if "alpha_c_width" in ds else math.nan
        phi, phi_se, n = layer_stat(ds, "phi_bulk", i)
        h, h_se, _ = layer_stat(ds, "h", i)
        phis = [layer_stat(ds, "phi_bulk", i, j) for j in js]
        slopes = [slope(A[js], [m for m, _, _ in phis], [s for _, s, _ in phis])]
        for name in ("Z", "Z_star", "frac_own_weight", "S"):
            st = [micro_stat(ds, name, i, j) for j in js]
            slopes.append(slope(A[js], [m for m, _ in st], [s for _, s in st]))
        rows.append([str(p), _fmt(ac, None, 4), _fmt(wd, None, 3), str(n), _fmt(phi, phi_se, 4),
                     _fmt(h, h_se, 3)]
                    + [_fmt(10 * s, 10 * e, 2) for s, e in slopes])
    return rows


PER_PREP_HEADER = ["prep", "alpha_c (deg)", "width (deg)", "static layers", "phi", "h (<d>)",
                   "dphi/10deg", "dZ/10deg", "dZ*/10deg", "d(removed)/10deg", "dS/10deg"]


def per_angle_rows(ds, numbers, stat) -> list[list[str]]:
    """One row per (prep, alpha) with a static layer: alpha, alpha/alpha_c, the static
    layers, then each of ``numbers`` as value ± se by ``stat(ds, name, i, j)``."""
    rows = []
    A = ds["alpha"].values.astype(float)
    for i, p in enumerate(ds["prep"].values):
        ac = _alpha_c(ds, i)
        for j in _static_angles(ds, i):
            vals = [stat(ds, name, i, j) for name, _ in numbers]
            rows.append([str(p), f"{A[j]:g}", _fmt(A[j] / ac, None, 2) if np.isfinite(ac) else "-",
                         str(int(ds["n_static"].values[i, j]))]
                        + [_fmt(v, e) for v, e in vals])
    return rows


def _layer_angle_stat(ds, name, i, j):
    m, s, _ = layer_stat(ds, name, i, j)
    return m, s


def near_limit_rows(ds) -> list[list[str]]:
    """Per (prep, alpha): the fraction of contacts in the mobilisation PDF's last bin
    (the quasi-sliding end, PDF x bin width) and the contact-angle lobes of the Fourier fit."""
    if "mobilisation_pdf" not in ds:
        return []
    m = ds["mobilisation"].values.astype(float)
    dm = float(np.diff(m).mean()) if m.size > 1 else math.nan
    rows = []
    A = ds["alpha"].values.astype(float)
    for i, p in enumerate(ds["prep"].values):
        ac = _alpha_c(ds, i)
        for j in _static_angles(ds, i):
            pdf = ds["mobilisation_pdf"].values[i, j]
            last = float(pdf[-1] * dm) if np.isfinite(pdf[-1]) else math.nan
            lobes = (", ".join(f"{v:.0f}" for v in ds["psi_lobe"].values[i, j] if np.isfinite(v))
                     if "psi_lobe" in ds else "-")
            rows.append([str(p), f"{A[j]:g}", _fmt(A[j] / ac, None, 2) if np.isfinite(ac) else "-",
                         _fmt(last, None, 3), lobes or "-"])
    return rows


def _table(header, rows) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def findings_markdown(ds) -> str:
    """The numbers of docs/results.md as Markdown tables (module docstring)."""
    head = ["prep", "alpha (deg)", "alpha/alpha_c", "static layers"]
    parts = [
        f"# Measured findings: scale `{ds.attrs.get('scale', '?')}`",
        "Made by `incline table` from the summary alone (src/incline/figures/findings.py "
        "says how each standard error is computed).",
        "## Per preparation", _table(PER_PREP_HEADER, per_prep_rows(ds)),
        "## Packing and thickness per angle",
        _table(head + [t for _, t in LAYER_NUMBERS],
               per_angle_rows(ds, LAYER_NUMBERS, _layer_angle_stat)),
        "## Contact network per angle (micro aggregates)",
        _table(head + [t for _, t in MICRO_NUMBERS], per_angle_rows(ds, MICRO_NUMBERS, micro_stat)),
        "## Elastic fit and direct tensor per angle",
        _table(head + [t for _, t in FIT_NUMBERS + DIRECT_NUMBERS],
               per_angle_rows(ds, FIT_NUMBERS + DIRECT_NUMBERS, fit_stat)),
        "## Near the Coulomb limit, and the contact-angle lobes",
        _table(["prep", "alpha (deg)", "alpha/alpha_c", "last mobilisation bin",
                "lobes psi (deg)"], near_limit_rows(ds)),
    ]
    return "\n\n".join(parts) + "\n"
