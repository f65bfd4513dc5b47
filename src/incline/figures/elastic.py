"""Figures of the stress response and the elastic fit: 2 (profiles with fits), 3 (fitting
technique) and 4 (moduli against alpha / alpha_c)."""
from __future__ import annotations

import numpy as np

from ._common import (NAMES, alpha_c, color, deg, fitted_alphas, has, marker, no_data, plt,
                      preps, spread)


def _theta(ds, want):
    """The theta of the summary nearest ``want`` (None if there is none)."""
    if "theta" not in ds.coords or ds.sizes["theta"] == 0:
        return None
    th = ds["theta"].values.astype(float)
    return float(th[np.argmin(np.abs(th - want))])


def _panels(ds):
    """The paper's three panels: (alpha, theta, label) per preparation."""
    out = []
    th0, th60 = _theta(ds, 0.0), _theta(ds, -60.0)
    low = {p: (fitted_alphas(ds, p) or [None])[0] for p in preps(ds)}
    high = {p: (fitted_alphas(ds, p) or [None])[-1] for p in preps(ds)}
    out.append(("(a)", low, th0, "smallest α"))
    out.append(("(b)", low, th60, "smallest α"))
    out.append(("(c)", high, th60, "largest static α (nearest α_c)"))
    return out


def _profile_panel(ax, ds, alphas, theta, every):
    t = ds["t"].values
    drawn = False
    for p in preps(ds):
        a = alphas.get(p)
        if a is None or theta is None:
            continue
        sel = dict(prep=p, alpha=a, theta=theta)
        c = color(p)
        lab = f"{p}, α = {deg(a)}"
        for comp, filled in (("nn", True), ("tn", False)):
            y = ds["sigma"].sel(component=comp, **sel).values
            e = ds["sigma_std"].sel(component=comp, **sel).values
            n = float(ds["n_loads"].sel(prep=p, alpha=a).values) if "n_loads" in ds else 1.0
            sem = e / np.sqrt(max(n, 1.0))
            k = slice(None, None, every)
            ax.errorbar(t[k], y[k], yerr=sem[k], fmt=marker(p), ms=3.5, lw=0.6, color=c,
                        mfc=c if filled else "white", mec=c, mew=0.8, capsize=0,
                        label=lab if comp == "nn" else None)
            f = ds["sigma_fit"].sel(component=comp, **sel).values
            ax.plot(t, f, "-" if filled else "--", color=c, lw=1.0)
        drawn = True
    if not drawn:
        no_data(ax)
    ax.axhline(0.0, color="0.6", lw=0.5)
    ax.set_xlabel("t / h")
    return drawn


def fig2_profiles(ds):
    """Bottom sigma_nn (filled) and sigma_tn (open) with the elastic fits (lines)."""
    fig, axes = plt.subplots(1, 3, figsize=(10.5, 3.4), sharey=True)
    if not has(ds, "sigma", "sigma_fit"):
        for ax in axes:
            no_data(ax)
        return fig
    every = max(1, ds.sizes["t"] // 40)
    for ax, (tag, alphas, theta, what) in zip(axes, _panels(ds)):
        _profile_panel(ax, ds, alphas, theta, every)
        th = "?" if theta is None else deg(theta)
        ax.set_title(f"{tag} {what}, θ = {th}")
        ax.legend(loc="upper left", handlelength=1.2)
    axes[0].set_ylabel(r"bottom stress $\sigma_{ij}\,h/F_0$")
    fig.text(0.5, -0.04, r"symbols: data, mean $\pm$ s.e.m. over loads (filled $\sigma_{nn}$, "
             r"open $\sigma_{tn}$); lines: elastic fits (solid $\sigma_{nn}$, dashed $\sigma_{tn}$)",
             ha="center", fontsize=8)
    return fig


def _map_choice(ds):
    """(prep, alpha) of the Delta(R, T) map: GG at its largest fitted alpha, else any."""
    for p in sorted(preps(ds), key=lambda q: q != "GG"):
        al = fitted_alphas(ds, p)
        if al:
            return p, al[-1]
    return None, None


def fig3_fitting(ds):
    """(a) Delta over (R, T) with the best fit; (b) Delta(tau) for four alphas."""
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9.0, 3.6), width_ratios=[1.0, 1.15])
    p, a = _map_choice(ds)
    if p is None or not has(ds, "Delta_RT", "R_map", "T_map"):
        no_data(ax)
        no_data(bx)
        return fig
    sel = dict(prep=p, alpha=a)
    R = ds["R_map"].sel(**sel).values
    T = ds["T_map"].sel(**sel).values
    D = ds["Delta_RT"].sel(**sel).values
    okr, okt = np.isfinite(R), np.isfinite(T)
    R, T, D = R[okr], T[okt], D[np.ix_(okr, okt)]
    if np.isfinite(D).any():
        lo, hi = np.nanmin(D), np.nanpercentile(D, 95)
        levels = np.linspace(lo, max(hi, lo * 1.001 + 1e-12), 16)
        cs = ax.contourf(T, R, np.clip(D, None, hi), levels=levels, cmap="viridis_r")
        ax.contour(T, R, D, levels=levels[::3], colors="k", linewidths=0.4)
        fig.colorbar(cs, ax=ax, label="Δ (Eq. DefDelta)", format="%.3g")
        ax.plot(float(ds["T"].sel(**sel)), float(ds["R"].sel(**sel)), "o", ms=8, mfc="white",
                mec="k", label="best fit")
        ax.legend(loc="upper right")
    else:
        no_data(ax, "no finite Δ on the map")
    ax.set_xlabel("T = E2 / E1")
    ax.set_ylabel("R")
    ax.set_title(f"(a) {p}, α = {deg(a)}: τ = {float(ds['tau'].sel(**sel)):.0f}°, "
                 f"ν21 = {float(ds['nu21'].sel(**sel)):.2f}")

    tau = ds["tau_grid"].values
    al = spread(fitted_alphas(ds, p), 4)
    cmap = plt.cm.plasma(np.linspace(0.0, 0.8, max(len(al), 1)))
    for k, a2 in enumerate(al):
        d = ds["Delta_tau"].sel(prep=p, alpha=a2).values
        bx.plot(tau, d, "-", color=cmap[k], lw=1.2, label=f"α = {deg(a2)}")
        tb = float(ds["tau"].sel(prep=p, alpha=a2))
        bx.plot(tb, np.interp(tb, tau, d), "*", color=cmap[k], ms=9, mec="k", mew=0.4)
        se = float(ds["tau_stderr"].sel(prep=p, alpha=a2)) if "tau_stderr" in ds else np.nan
        if np.isfinite(se):      # the bootstrap standard error of tau
            bx.errorbar(tb, np.interp(tb, tau, d), xerr=se, color=cmap[k], capsize=2, lw=0.8)
        if "tau_direct" in ds and np.isfinite(float(ds["tau_direct"].sel(prep=p, alpha=a2))):
            bx.axvline(float(ds["tau_direct"].sel(prep=p, alpha=a2)) % 180.0, color=cmap[k],
                       ls=":", lw=1.0)
    bx.set_xlabel("orthotropic angle τ (deg)")
    bx.set_ylabel("Δ, best R, T, ν21 at each τ")
    bx.set_xlim(tau.min(), tau.max())
    bx.set_xticks(np.arange(0, 181, 30))
    bx.set_title(f"(b) {p}: Δ(τ) (★ best τ ± bootstrap s.e.; dotted: direct τ)"
                 if "tau_direct" in ds else f"(b) {p}: Δ(τ) (★ best τ ± bootstrap s.e.)")
    bx.legend(loc="best")
    fig.tight_layout()
    return fig


def fig4_moduli(ds):
    """G/E1 and E2/E1 against alpha / alpha_c, all preparations, with bootstrap error bars;
    open symbols: the direct tensor, where collected."""
    fig, axes = plt.subplots(1, 2, figsize=(8.0, 3.2))
    if not has(ds, "G_over_E1", "E2_over_E1"):
        for ax in axes:
            no_data(ax)
        return fig
    notes = []
    any_ac = False
    for p in preps(ds):
        al = fitted_alphas(ds, p)
        if not al:
            continue
        ac, how = alpha_c(ds, p)
        scale = ac if np.isfinite(ac) else 1.0
        any_ac |= bool(np.isfinite(ac))
        if how != "scan":
            notes.append(f"{p}: α_c = {ac:.1f}° ({how})" if np.isfinite(ac)
                         else f"{p}: α_c unknown, x is α in degrees")
        x = np.array(al) / scale
        for ax, name in zip(axes, ("G_over_E1", "E2_over_E1")):
            y = ds[name].sel(prep=p, alpha=al).values
            e = ds[f"{name}_stderr"].sel(prep=p, alpha=al).values
            ax.errorbar(x, y, yerr=e, fmt=marker(p) + "-", color=color(p), ms=4, lw=0.8,
                        capsize=2, label=NAMES.get(p, p))
            dn = f"{name}_direct"
            if dn in ds and np.isfinite(ds[dn].sel(prep=p, alpha=al).values).any():
                ax.errorbar(x, ds[dn].sel(prep=p, alpha=al).values,
                            yerr=ds[f"{dn}_stderr"].sel(prep=p, alpha=al).values,
                            fmt=marker(p) + "--", color=color(p), mfc="white", ms=4, lw=0.6,
                            capsize=2, label=f"{p}, direct tensor")
    axes[0].set_ylabel("G / E1")
    axes[1].set_ylabel("E2 / E1")
    for tag, ax in zip("ab", axes):
        ax.set_xlabel("α / α_c" if any_ac else "α (deg)")
        ax.set_title(f"({tag})")
        ax.legend(loc="best", fontsize=7 if "G_over_E1_direct" in ds else None)
    if notes:
        fig.text(0.5, -0.03, "; ".join(notes), ha="center", fontsize=7.5)
    fig.tight_layout()
    return fig
