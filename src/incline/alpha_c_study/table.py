"""The alpha_c study's results as the Markdown of docs/alpha_c.md: one table row per scan and
one line of static counts per angle, written from an AlphaCStudy dataset alone (so that the
page quotes what the committed data give)."""
from __future__ import annotations

import math

from .trend import line as trend_line
from .trend import trends

HEADER = ("| variant | prep | N | h (<d>) | seeds | resolution | alpha_c (deg) | transition: all "
          "static - none static (width) | phi_bulk (lowest 2 angles) | status, rounds | layers |")


def scans(ds):
    """(variant, prep) pairs with at least one layer in the dataset, in its order."""
    return [(str(v), str(p)) for v in ds.variant.values for p in ds.prep.values
            if float(ds.n_runs.sel(variant=v, prep=p).sum()) > 0]


def _num(x: float) -> str:
    return "-" if math.isnan(x) else f"{x:g}"


def row(ds, variant: str, prep: str) -> str:
    """The table row of one scan: N, measured h (mean over its static layers), seeds,
    resolution (deg), alpha_c (deg, bold), the transition from the last angle with every seed
    static to the first with none (and its width), phi_bulk (mean +- standard error over the
    static layers at the phi_angles lowest angles), how the scan ended and in how many rounds,
    and the number of layers."""
    r = ds.sel(variant=variant, prep=prep)
    sel = (ds.layer_variant.values == variant) & (ds.layer_prep.values == prep)
    seeds = len(set(ds.layer_seed.values[sel].tolist()))
    status = str(r.scan_status.values) or "no state"
    return (f"| {variant} | {prep} | {int(ds.n_grains.sel(variant=variant))} | {float(r.h):.1f} "
            f"| {seeds} | {float(ds.resolution.sel(variant=variant)):g} "
            f"| **{float(r.alpha_c):.2f}** | {_num(float(r.alpha_all_static))} - "
            f"{_num(float(r.alpha_none_static))} ({_num(float(r.transition_width))}) "
            f"| {float(r.phi):.4f} +- {float(r.phi_se):.4f} | {status}, {int(r.scan_rounds)} "
            f"| {int(sel.sum())} |")


def counts(ds, variant: str, prep: str) -> str:
    """The static layers of one scan at each angle it ran: 'variant prep: alpha: n, ...'."""
    r = ds.sel(variant=variant, prep=prep)
    ran = [(float(a), int(n)) for a, n, m in zip(ds.alpha.values, r.n_static.values,
                                                 r.n_runs.values) if m == m and m > 0]
    return f"- {variant} {prep}: " + ", ".join(f"{a:g}: {n}" for a, n in ran)


def markdown(ds) -> str:
    """The table (header and one row per scan), the static counts and, per preparation with
    at least 3 thicknesses, its alpha_c(h) trends (:mod:`.trend`: the reference's series and
    any other, :func:`.variants.series`), as docs/alpha_c.md holds them."""
    lines = [HEADER, "|" + "---|" * HEADER.count(" | ") + "---|"]
    lines += [row(ds, v, p) for v, p in scans(ds)]
    lines += ["", "Static counts per angle (of the seeds):", ""]
    lines += [counts(ds, v, p) for v, p in scans(ds)]
    found = [t for p in ds.prep.values for t in trends(ds, str(p))]
    if found:
        lines += ["", "alpha_c(h) against the stopping angle's forms (src/incline/alpha_c_study/"
                  "trend.py):", ""]
        lines += [trend_line(t) for t in found]
    return "\n".join(lines) + "\n"
