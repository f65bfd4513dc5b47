"""The alpha_c study's figure (issue 19), from an AlphaCStudy dataset
(:mod:`incline.alpha_c_study.collect`).

Top row: alpha_c (degrees) per preparation, the bars spanning the transition (from the last
angle where every seed was static to the first where none was); bottom row: phi_bulk of the
static layers at the scans' lowest angles, bars one standard error. First column: against the
measured thickness h (<d>) for the *thickness* variants, those with the reference's options
(only N and aspect differ), and, as open markers, those whose rain is also cut into slices
(``rl_slices``, which a thick RL layer needs: docs/alpha_c.md), with the plateau form of
the stopping angle fitted to them dashed (:mod:`incline.alpha_c_study.trend`, where a
preparation has 3 thicknesses or more), and, white markers on a dotted line, each thickness
series at other option values (:func:`incline.alpha_c_study.variants.series`: e.g. kn =
1e4 at h ~ 12, 24 and 48; its trend is in the table); one further column per
option that a variant alone changes from the reference (kn, restitution, kt/kn, base spacing,
...; a choice such as the AV arrest mode on a categorical axis), the reference drawn at its
own value. Per preparation, an option that preparation never reads is not counted as a
change (``av_*`` options for RL and GG, ``gg_*`` for RL and AV, ``rl_*`` for GG: AV starts
from the rain). Variants that change several options at once are in the dataset, not in the
figure.
"""
from __future__ import annotations

import numpy as np

from ..alpha_c_study.trend import plateau_curve, thickness_trend
from ..alpha_c_study.variants import groups, hollow_thickness, series
from ._common import color, marker, plt

LABELS = {"kn": "kn (<m> g / <d>)", "restitution": "restitution e",
          "kt_over_kn": "kt / kn", "base_spacing": "base spacing (<d>)",
          "base_d_scale": "base disc diameter / grain's", "mu": "friction mu"}


#: columns per block: a study varying more options wraps onto further pairs of rows
MAX_COLUMNS = 5


def _categories(values):
    """The distinct values in order if any is not a number (a categorical option), else None."""
    try:
        [float(v) for v in values]
        return None
    except (TypeError, ValueError):
        return list(dict.fromkeys(str(v) for v in values))


#: how the h column draws a thickness series other than the reference's (variants.series)
SERIES_STYLE = {"mfc": "white", "ls": ":"}
#: how it draws the variants whose rain is also cut into slices (variants.hollow_thickness)
HOLLOW_STYLE = {"mfc": "none", "ls": "none"}
#: the two rows: (variable, its bars)
ROWS = (("alpha_c", "transition"), ("phi", "phi_se"))


def _points(ax, ds, variants, x_of, y, err, prep, label, style=None):
    xs, ys, lo, hi = [], [], [], []
    for v in variants:
        r = ds.sel(variant=v, prep=prep)
        x, val = x_of(v), float(r[y])
        if not (np.isfinite(x) and np.isfinite(val)):
            continue
        xs.append(x)
        ys.append(val)
        if err == "transition":
            a, b = float(r["alpha_all_static"]), float(r["alpha_none_static"])
            lo.append(val - a if np.isfinite(a) else 0.0)
            hi.append(b - val if np.isfinite(b) else 0.0)
        else:
            e = float(r[err])
            lo.append(e if np.isfinite(e) else 0.0)
            hi.append(e if np.isfinite(e) else 0.0)
    if xs:
        order = np.argsort(xs)
        ax.errorbar(np.array(xs)[order], np.array(ys)[order],
                    yerr=[np.array(lo)[order], np.array(hi)[order]], color=color(prep),
                    marker=marker(prep), ms=4, lw=1, capsize=2, label=label,
                    **(style or {}))


def figure(ds):
    """The figure (module docstring) as a matplotlib Figure."""
    preps = [str(p) for p in ds.prep.values]
    ref = groups(ds)[0]
    per = {p: groups(ds, p) for p in preps}
    hollow = {p: hollow_thickness(ds, p) for p in preps}
    sens = {}
    for p in preps:
        for key, vs in per[p][2].items():
            sens.setdefault(key, [])
            sens[key] += [v for v in vs if v not in sens[key]]
    cols = ["h"] + sorted(sens)
    nc = min(len(cols), MAX_COLUMNS)          # columns per block of two rows (alpha_c, phi)
    nb = -(-len(cols) // nc)
    grid = plt.subplots(2 * nb, nc, figsize=(3.0 * nc, 5.0 * nb), squeeze=False, sharey="row")
    fig = grid[0]
    # the last block's empty places: the first holds the legend, the others go
    empty = [grid[1][2 * (k // nc) + r, k % nc] for k in range(len(cols), nb * nc) for r in (0, 1)]
    spare = empty[0] if empty else None
    if spare is not None:
        spare.set_axis_off()
    for ax in empty[1:]:
        fig.delaxes(ax)
    # axes[r, c]: row r (0 alpha_c, 1 phi) of column c, whichever block it is in
    axes = np.array([[grid[1][2 * (c // nc) + r, c % nc] for c in range(len(cols))]
                     for r in (0, 1)])
    for c, key in enumerate(cols):
        if key == "h":
            variants = []
            x_of = {p: (lambda v, p=p: float(ds["h"].sel(variant=v, prep=p))) for p in preps}
            xlabel = "h (<d>)"
        else:
            variants = sens[key]
            values = [ds[f"option_{key}"].sel(variant=v).values.item() for v in variants]
            cats = _categories(values)
            if cats is None:
                x_of = {p: (lambda v, k=key: float(ds[f"option_{k}"].sel(variant=v))) for p in preps}
            else:   # a choice (an arrest mode, a dynamics): one tick per value, the reference's first
                tick = {v: float(cats.index(str(val))) for v, val in zip(variants, values)}
                x_of = {p: tick.__getitem__ for p in preps}
                for r in (0, 1):
                    axes[r, c].set_xticks(range(len(cats)), cats, rotation=20, fontsize=7)
                    axes[r, c].set_xlim(-0.5, len(cats) - 0.5)
            xlabel = LABELS.get(key, key)
        for p in preps:
            mine = per[p][1] if key == "h" else per[p][2].get(key, [])
            for r, (y, err) in enumerate(ROWS):
                _points(axes[r, c], ds, mine, x_of[p], y, err, p, p)
            trend = thickness_trend(ds, p) if key == "h" else None
            if trend is not None:   # the plateau form of theta_stop(h), dashed (docs/alpha_c.md)
                hs = np.geomspace(trend["h"][0], trend["h"][-1], 50)
                axes[0, c].plot(hs, plateau_curve(trend["alpha_inf"], trend["c"], hs), ls="--",
                                lw=0.8, color=color(p),
                                label=f"{p}: tan alpha_inf + c/h, alpha_inf {trend['alpha_inf']:.1f}")
            extra = ([(f"{p}, {label}", members, SERIES_STYLE) for label, members in series(ds, p)]
                     + [(f"{p}, rain in slices", hollow[p], HOLLOW_STYLE)]) if key == "h" else []
            for label, members, style in extra:
                for r, (y, err) in enumerate(ROWS):
                    _points(axes[r, c], ds, members, x_of[p], y, err, p, label, style=style)
        for r in (0, 1):
            axes[r, c].set_xlabel(xlabel)
            xs = [x_of[preps[0]](v) for v in variants]
            xs = [x for x in xs if np.isfinite(x)]
            # a log axis for a wide positive range (kn); linear where a value is 0 (an option
            # off in the reference, as rolling_friction), which a log axis cannot show
            if key != "h" and xs and min(xs) > 0 and max(xs) / min(xs) >= 10:
                axes[r, c].set_xscale("log")
        title = "thickness" if key == "h" else f"{key} (reference {ref})"
        axes[0, c].set_title(title)
    for c in range(0, len(cols), nc):
        axes[0, c].set_ylabel("alpha_c (deg)")
        axes[1, c].set_ylabel("phi_bulk")
    handles = {}
    for ax in axes[0]:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(lab, h)
    if handles and spare is not None:
        spare.legend(handles.values(), handles.keys(), loc="upper left", fontsize=8)
    elif handles:
        axes[0, 0].legend(handles.values(), handles.keys(), loc="upper right", fontsize=6)
    fig.tight_layout()
    return fig
