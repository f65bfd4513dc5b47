"""Figures of the contact network: 5 (Z, Z*, mobilisation, contact-angle distributions,
tau and the lobe angles) and 6 (mobilisation PDFs, redundancy S, quasi-sliding map)."""
from __future__ import annotations

import numpy as np

from ._common import (NAMES, alpha_c, color, deg, has, marker, no_data, plt, preps,
                      spread, static_alphas)
from .layers import draw_sliding_map


def _col(ds, name, p):
    return ds[name].sel(prep=p).values if name in ds else None


def _scalar_vs_alpha(ax, ds, p, name, **kw):
    al = static_alphas(ds, p)
    if not al or name not in ds:
        return None
    y = ds[name].sel(prep=p, alpha=al).values
    e = ds[f"{name}_std"].sel(prep=p, alpha=al).values if f"{name}_std" in ds else None
    if e is not None:
        e = np.where(np.isfinite(e), e, 0.0)
    return ax.errorbar(al, y, yerr=e, capsize=1.5, lw=0.8, **kw)


def fig5_micro(ds):
    """Per preparation (rows): (a) Z, Z*, mean mobilisation against alpha; (b) polar P(psi)
    at three alphas with the Fourier fit; (c) tau and the four lobe / trough angles."""
    P = preps(ds) or ["GG"]
    fig = plt.figure(figsize=(11.0, 3.3 * len(P)))
    gs = fig.add_gridspec(len(P), 3, width_ratios=[1.2, 1.0, 1.2], wspace=0.5, hspace=0.65)
    for r, p in enumerate(P):
        ax = fig.add_subplot(gs[r, 0])
        ok = _scalar_vs_alpha(ax, ds, p, "Z", fmt="o-", color="k", ms=4, label="Z")
        _scalar_vs_alpha(ax, ds, p, "Z_star", fmt="s-", color="0.45", ms=4, label="Z*")
        if ok is None:
            no_data(ax)
        else:
            ax.axhline(3.0, color="0.6", lw=0.6, ls=":")
            lo, hi = ax.get_ylim()
            ax.set_ylim(min(lo, 3.0 - 0.08 * (hi - 3.0)), hi)
            ax.text(0.99, 3.0, "Z_iso = 3", ha="right", va="top", fontsize=7,
                    transform=ax.get_yaxis_transform(), color="0.4")
            ax2 = ax.twinx()
            _scalar_vs_alpha(ax2, ds, p, "mobilisation_mean", fmt="^--", color=color(p), ms=4,
                             mfc="white", label="⟨|f_t|/(μ f_n)⟩")
            ax2.set_ylabel("⟨|f_t| / (μ f_n)⟩", color=color(p))
            ax2.tick_params(axis="y", colors=color(p))
            h1, l1 = ax.get_legend_handles_labels()
            h2, l2 = ax2.get_legend_handles_labels()
            ax.legend(h1 + h2, l1 + l2, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=3,
                      fontsize=7, handlelength=1.5, columnspacing=0.8)
        ax.set_xlabel("α (deg)")
        ax.set_ylabel("coordination")
        ax.set_title(f"(a) {NAMES.get(p, p)}")

        bx = fig.add_subplot(gs[r, 1], projection="polar")
        bx.set_theta_zero_location("S")      # +n (into the layer) points down
        bx.set_theta_direction(1)            # towards +t (downhill, right): counter-clockwise
        al = spread(static_alphas(ds, p), 3)
        if has(ds, "P_psi", "P_psi_fit") and al:
            cols = plt.cm.viridis(np.linspace(0.0, 0.85, len(al)))
            psi = np.radians(ds["psi"].values)
            psif = np.radians(ds["psi_fit"].values)
            for k, a in enumerate(al):
                y = ds["P_psi"].sel(prep=p, alpha=a).values
                f = ds["P_psi_fit"].sel(prep=p, alpha=a).values
                bx.plot(np.r_[psi, psi + np.pi], np.r_[y, y], ".", color=cols[k], ms=3)
                bx.plot(np.r_[psif, psif + np.pi, psif[:1]], np.r_[f, f, f[:1]], "-",
                        color=cols[k], lw=1.1, label=f"α = {deg(a)}")
            bx.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=3, fontsize=7,
                      handlelength=1.0, columnspacing=0.8)
        else:
            no_data(bx)
        bx.set_xticks(np.radians([0, 90, 180, 270]))
        bx.set_xticklabels(["+n", "+t", "−n", "−t"])
        bx.set_yticklabels([])
        bx.set_title("(b) P(ψ) (dots), Fourier fit (lines)", pad=14)

        cx = fig.add_subplot(gs[r, 2])
        al = static_alphas(ds, p)
        drawn = False
        if "tau" in ds:
            st = ds["fit_status"].sel(prep=p).values if "fit_status" in ds else None
            fa = [float(a) for a, s in zip(ds["alpha"].values, st)] if st is not None else []
            fa = [a for a, s in zip(fa, st) if s == 1]
            if fa:
                cx.errorbar(fa, ds["tau"].sel(prep=p, alpha=fa).values,
                            yerr=ds["tau_stderr"].sel(prep=p, alpha=fa).values, fmt="*",
                            color="k", ms=8, capsize=1.5, lw=0.8, label="τ (fit)")
                drawn = True
        if has(ds, "psi_lobe", "psi_trough") and al:
            styles = [("psi_lobe", 1, "#d62728", "lobe 1"), ("psi_lobe", 2, "#ff7f0e", "lobe 2"),
                      ("psi_trough", 1, "#1f77b4", "between lobes 1"),
                      ("psi_trough", 2, "#17becf", "between lobes 2")]
            for name, k, c, lab in styles:
                dim = "lobe" if name == "psi_lobe" else "trough"
                y = ds[name].sel({"prep": p, "alpha": al, dim: k}).values
                cx.plot(al, y, "o-", color=c, ms=3, lw=0.8, mfc="white", label=lab)
            drawn = True
        if not drawn:
            no_data(cx)
        cx.set_ylim(0, 180)
        cx.set_yticks(np.arange(0, 181, 45))
        cx.set_xlabel("α (deg)")
        cx.set_ylabel("angle from +n (deg)")
        cx.set_title("(c) τ and contact-angle directions")
        cx.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=6.5)
    return fig


def _pdf_panel(ax, ds, p, tag):
    al = spread(static_alphas(ds, p), 5)
    if "mobilisation_pdf" not in ds or not al or p not in preps(ds):
        no_data(ax, f"no {p} data")
    else:
        m = ds["mobilisation"].values
        cols = plt.cm.viridis(np.linspace(0.0, 0.85, len(al)))
        for k, a in enumerate(al):
            y = ds["mobilisation_pdf"].sel(prep=p, alpha=a).values
            ax.plot(m, y, "o-", ms=2.5, lw=0.9, color=cols[k], label=f"α = {deg(a)}")
        ax.legend(loc="upper right", fontsize=7)
    ax.set_xlim(0, 1)
    ax.set_ylim(bottom=0)
    ax.set_xlabel("mobilisation |f_t| / (μ f_n)")
    ax.set_ylabel("PDF")
    ax.set_title(f"({tag}) {p}")


def fig6_mobilisation(ds):
    """(a, b) mobilisation PDFs of GG and AV; (c) S against alpha / alpha_c; (d) the
    quasi-sliding contacts of the layer nearest alpha_c."""
    fig = plt.figure(figsize=(10.0, 6.6))
    gs = fig.add_gridspec(2, 3, height_ratios=[1.0, 0.95], hspace=0.42, wspace=0.35)
    _pdf_panel(fig.add_subplot(gs[0, 0]), ds, "GG", "a")
    _pdf_panel(fig.add_subplot(gs[0, 1]), ds, "AV", "b")
    cx = fig.add_subplot(gs[0, 2])
    drawn = False
    any_ac = False
    for p in preps(ds):
        al = static_alphas(ds, p)
        if "S" not in ds or not al:
            continue
        ac, how = alpha_c(ds, p)
        any_ac |= bool(np.isfinite(ac))
        x = np.array(al) / (ac if np.isfinite(ac) else 1.0)
        y = ds["S"].sel(prep=p, alpha=al).values
        e = ds["S_std"].sel(prep=p, alpha=al).values if "S_std" in ds else None
        cx.errorbar(x, y, yerr=None if e is None else np.where(np.isfinite(e), e, 0), fmt=marker(p) + "-",
                    color=color(p), ms=4, lw=0.8, capsize=1.5, label=p)
        drawn = True
    if drawn:
        cx.axhline(1.0, color="0.5", lw=0.6, ls=":")
        cx.legend(loc="best")
    else:
        no_data(cx)
    cx.set_xlabel("α / α_c" if any_ac else "α (deg)")
    cx.set_ylabel("redundancy S = (2 n_c − n_s) / (3N)")
    cx.set_title("(c) redundancy factor")
    dx = fig.add_subplot(gs[1, :])
    draw_sliding_map(dx, ds)
    return fig
