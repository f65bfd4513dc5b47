"""Pictures of single layers (figure 1 and figure 6d), from the ``snap_*`` and ``slide_*``
variables of the summary."""
from __future__ import annotations

import numpy as np
from matplotlib.collections import LineCollection, PatchCollection
from matplotlib.patches import Circle

from ._common import deg, no_data, plt


def _layer(ds, prefix):
    g = {v: ds[f"{prefix}_{v}"].values for v in ("x", "y", "radius", "fixed")}
    c = {v: ds[f"{prefix}_{v}"].values for v in ("contact_i", "contact_j", "fn")}
    keep = np.isfinite(g["x"])
    g = {k: v[keep] for k, v in g.items()}
    ck = c["contact_i"] >= 0
    c = {k: v[np.isfinite(c["fn"]) & ck] for k, v in c.items()}
    L = float(ds.attrs.get(f"{prefix}_L", np.ptp(g["x"]) + 1.0))
    return g, c, L


def _segments(g, ci, cj, L):
    """Centre-to-centre segments of contacts, with the nearest periodic image of j."""
    ci = ci.astype(np.int64)
    cj = cj.astype(np.int64)
    x0, y0 = np.mod(g["x"][ci], L), g["y"][ci]
    dx = g["x"][cj] - g["x"][ci]
    dx -= L * np.round(dx / L)
    dy = g["y"][cj] - g["y"][ci]
    return np.stack([np.stack([x0, y0], -1), np.stack([x0 + dx, y0 + dy], -1)], 1)


def draw_grains(ax, g, L, face="0.85", edge="0.35", fixed_face="white", lw=0.3):
    circles = [Circle((np.mod(x, L), y), r) for x, y, r in zip(g["x"], g["y"], g["radius"])]
    faces = [fixed_face if f else face for f in g["fixed"]]
    ax.add_collection(PatchCollection(circles, facecolors=faces, edgecolors=edge,
                                      linewidths=lw, zorder=1))
    top = float(np.max(g["y"] + g["radius"])) if g["y"].size else 1.0
    ax.set_xlim(-0.5, L + 0.5)
    ax.set_ylim(float(np.min(g["y"] - g["radius"])) - 0.5 if g["y"].size else 0, top + 0.5)
    ax.set_aspect("equal")


def fig1_layer(ds):
    """Layer snapshot (grains, fixed substrate, force chains) with phi(n) and Z(n)."""
    if "snap_x" not in ds:
        fig, ax = plt.subplots(figsize=(7.2, 2.5))
        no_data(ax, "no static layer to draw")
        ax.set_axis_off()
        return fig
    g, c, L = _layer(ds, "snap")
    h = float(ds.attrs.get("snap_h", np.nan))
    ylo = float(np.min(g["y"] - g["radius"])) - 0.5
    yhi = float(np.max(g["y"] + g["radius"])) + 0.5
    w_snap = 5.8
    h_snap = max(w_snap * (yhi - ylo) / (L + 1.0), 1.2)
    fig = plt.figure(figsize=(w_snap + 1.9, h_snap + 1.0))
    gs = fig.add_gridspec(1, 2, width_ratios=[w_snap, 1.1], wspace=0.05,
                          left=0.07, right=0.9, bottom=0.8 / (h_snap + 1.0),
                          top=1 - 0.45 / (h_snap + 1.0))
    ax = fig.add_subplot(gs[0])
    draw_grains(ax, g, L)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlim(-0.5, L + 0.5)
    ax.set_ylim(ylo, yhi)
    mobile = ~(g["fixed"][c["contact_i"].astype(int)].astype(bool)
               & g["fixed"][c["contact_j"].astype(int)].astype(bool))
    fn = c["fn"]
    if mobile.any():
        mean = np.mean(fn[mobile])
        strong = mobile & (fn > mean)
        seg = _segments(g, c["contact_i"][strong], c["contact_j"][strong], L)
        lw = np.clip(1.2 * fn[strong] / mean, 0.3, 3.0)
        shade = np.clip((fn[strong] / mean - 1.0) / 3.0, 0.0, 1.0)
        cols = plt.cm.YlOrRd(0.35 + 0.6 * shade)
        ax.add_collection(LineCollection(seg, linewidths=lw, colors=cols, zorder=2,
                                         capstyle="round"))
    prep = ds.attrs.get("snap_prep", "?")
    alpha = ds.attrs.get("snap_alpha", np.nan)
    ax.set_title(f"{prep} layer at α = {deg(alpha)} (seed {ds.attrs.get('snap_seed', '?')}): "
                 f"N = {int((g['fixed'] == 0).sum())}, h = {h:.1f} ⟨d⟩", loc="left")
    ax.set_xlabel("x (along the slope, downhill) / ⟨d⟩")
    ax.set_ylabel("y / ⟨d⟩")

    ax2 = fig.add_subplot(gs[1], sharey=ax)
    ax2.tick_params(axis="y", labelleft=False)
    if "snap_phi_profile" in ds and "n" in ds.coords and np.isfinite(h):
        ys = float(ds.attrs.get("snap_y_surface", yhi - 0.5))
        y = ys - ds["n"].values * h
        ax2.plot(ds["snap_phi_profile"].values, y, "k-", lw=1.2)
        ax2.set_xlabel("φ(n)")
        ax3 = ax2.twiny()
        ax3.plot(ds["snap_Z_profile"].values, y, "-", color="#c01010", lw=1.2)
        ax3.set_xlabel("Z(n)", color="#c01010")
        ax3.tick_params(axis="x", colors="#c01010")
        sec = ax2.secondary_yaxis("right", functions=(lambda v: (ys - v) / h,
                                                      lambda n: ys - n * h))
        sec.set_ylabel("depth n / h")
    else:
        no_data(ax2, "no profiles")
    return fig


def draw_sliding_map(ax, ds):
    """Figure 6d: quasi-sliding contacts (bold dashes) of the layer nearest alpha_c."""
    if "slide_x" not in ds or "slide_quasi_sliding" not in ds:
        no_data(ax, "no static layer near alpha_c")
        return
    g, _, L = _layer(ds, "slide")
    draw_grains(ax, g, L, face="0.93", edge="0.6", lw=0.25)
    flag = ds["slide_quasi_sliding"].values.astype(bool)
    ci = ds["slide_contact_i"].values[flag]
    cj = ds["slide_contact_j"].values[flag]
    if ci.size:
        seg = _segments(g, ci, cj, L)
        ax.add_collection(LineCollection(seg, linewidths=2.2, colors="#b00000", zorder=3))
    eps = ds.attrs.get("slide_epsilon", 0.01)
    ax.set_title(f"(d) quasi-sliding contacts (|f_t| ≥ (1 − {eps:g}) μ f_n, bold dashes): "
                 f"{ds.attrs.get('slide_prep', '?')} layer at α = "
                 f"{deg(ds.attrs.get('slide_alpha', np.nan))}, {int(flag.sum())} contacts")
    ax.set_xlabel("x (along the slope) / ⟨d⟩")
    ax.set_ylabel("y / ⟨d⟩")
