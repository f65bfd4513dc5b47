"""Shared pieces of the figures: style, the choice of panels from what the summary holds,
writing PNG and PDF. Figures read the summary dataset only (``incline.collect``)."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COLORS = {"GG": "#1f5fbf", "RL": "#2e9e44", "AV": "#d0461f"}
MARKERS = {"GG": "o", "RL": "s", "AV": "^"}
NAMES = {"GG": "GG (grain by grain)", "RL": "RL (rain-like)", "AV": "AV (avalanched)"}

plt.rcParams.update({
    "font.size": 9, "axes.labelsize": 9, "axes.titlesize": 9, "legend.fontsize": 7.5,
    "xtick.labelsize": 8, "ytick.labelsize": 8, "figure.dpi": 100,
    "savefig.bbox": "tight", "axes.grid": False, "legend.frameon": False,
    "pdf.fonttype": 42,
})


def color(prep):
    return COLORS.get(str(prep), "0.3")


def marker(prep):
    return MARKERS.get(str(prep), "D")


def preps(ds):
    return [str(p) for p in ds["prep"].values] if "prep" in ds.coords else []


def has(ds, *names):
    return all(n in ds for n in names)


def fitted_alphas(ds, prep):
    """Angles of ``prep`` with a fit, ascending."""
    if not has(ds, "fit_status") or str(prep) not in preps(ds):
        return []
    st = ds["fit_status"].sel(prep=prep).values
    return [float(a) for a, s in zip(ds["alpha"].values, st) if s == 1]


def static_alphas(ds, prep):
    """Angles of ``prep`` with at least one static layer, ascending."""
    if not has(ds, "n_static") or str(prep) not in preps(ds):
        return []
    n = ds["n_static"].sel(prep=prep).values
    return [float(a) for a, k in zip(ds["alpha"].values, n) if k > 0]


def alpha_c(ds, prep):
    """(alpha_c of ``prep``, how it was obtained). Where the scan gave no value for this
    preparation, the mean of the others' (the paper does so for RL); else NaN."""
    if "alpha_c" not in ds or str(prep) not in preps(ds):
        return float("nan"), "none"
    v = float(ds["alpha_c"].sel(prep=prep).values)
    if np.isfinite(v):
        return v, "scan"
    others = ds["alpha_c"].values.astype(float)
    others = others[np.isfinite(others)]
    if others.size:
        return float(others.mean()), "mean of the other preparations"
    return float("nan"), "none"


def spread(values, k):
    """``k`` entries of the sorted ``values``, evenly spread, the ends included."""
    values = list(values)
    if len(values) <= k:
        return values
    idx = np.unique(np.round(np.linspace(0, len(values) - 1, k)).astype(int))
    return [values[i] for i in idx]


def no_data(ax, text="no data at this scale"):
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center",
            fontsize=8, color="0.4", wrap=True)


def deg(a):
    return f"{float(a):g}°"


def save(fig, outdir, name, dpi=150):
    """Write ``name``.png and ``name``.pdf under ``outdir``; returns both paths."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    paths = []
    for ext in ("png", "pdf"):
        p = outdir / f"{name}.{ext}"
        tmp = p.with_name(f".{p.stem}.tmp.{ext}")
        fig.savefig(tmp, dpi=dpi, metadata={"CreationDate": None} if ext == "pdf" else None)
        tmp.replace(p)
        paths.append(p)
    plt.close(fig)
    return paths
