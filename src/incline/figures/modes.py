"""Figure 7: the vibration modes of the static layers against alpha / alpha_c (issue 18):
(a) the low-frequency density of states D(omega) at the lowest and highest static angle of
each preparation, (b) omega* (where D(omega)/omega falls below 0.8 of its maximum: the end of the 2D Debye
regime), (c) the share of soft modes
(omega < soft_omega omega_0), (d) zero modes and the rigidity count 3N - constraints; every contact
sticking (filled, solid) and the quasi-sliding ones sliding (open, dashed). From the
summary's ``modes_*`` variables only (incline.collect.add_modes)."""
from __future__ import annotations

import numpy as np

from ._common import NAMES, alpha_c, color, has, marker, no_data, plt, preps

RULE_STYLE = {"sticking": dict(ls="-", mfc=None), "sliding": dict(ls="--", mfc="white")}
LOW_OMEGA = 1.0          # panel (a) shows D(omega) for omega < LOW_OMEGA omega_0


def modes_alphas(ds, prep):
    """Angles of ``prep`` with a modes aggregate, ascending."""
    if not has(ds, "modes_n_layers") or str(prep) not in preps(ds):
        return []
    n = ds["modes_n_layers"].sel(prep=prep).values
    return [float(a) for a, k in zip(ds["alpha"].values, n) if k > 0]


def _x(ds, p, al):
    """alpha / alpha_c of the angles ``al`` (alpha itself where alpha_c is unknown)."""
    ac, _ = alpha_c(ds, p)
    al = np.asarray(al, float)
    return (al / ac, True) if np.isfinite(ac) and ac > 0 else (al, False)


def draw_fig7(ds):
    """The figure and its four axes (see the module docstring); every data line carries a
    gid ``name:prep:rule`` (``dos:prep:alpha:rule`` in panel a) naming what it plots."""
    fig, axes = plt.subplots(2, 2, figsize=(9.0, 6.6))
    fig.subplots_adjust(wspace=0.32, hspace=0.42)
    (a, b), (c, d) = axes
    rules = [str(r) for r in ds["contact_rule"].values] if "contact_rule" in ds.coords else []
    P = [p for p in preps(ds) if modes_alphas(ds, p)]
    if not P or not has(ds, "modes_dos"):
        for ax in axes.ravel():
            no_data(ax)
        return fig, axes
    w = ds["omega"].values
    low = w < LOW_OMEGA
    scaled = True
    for p in P:
        al = modes_alphas(ds, p)
        x, ok = _x(ds, p, al)
        scaled &= ok
        for k, alpha in enumerate(sorted({al[0], al[-1]})):
            for rule in rules:
                y = ds["modes_dos"].sel(prep=p, alpha=alpha, contact_rule=rule).values
                ln, = a.plot(w[low], y[low], color=color(p), ls=RULE_STYLE[rule]["ls"],
                             lw=0.8 if alpha == al[0] and len(al) > 1 else 1.6,
                             label=f"{p} {alpha:g}° {rule}")
                ln.set_gid(f"dos:{p}:{alpha:g}:{rule}")
        for ax, name in ((b, "omega_star"), (c, "soft_fraction"), (d, "n_zero")):
            for rule in rules:
                y = ds[f"modes_{name}"].sel(prep=p, alpha=al, contact_rule=rule).values
                e = ds[f"modes_{name}_std"].sel(prep=p, alpha=al, contact_rule=rule).values
                cont = ax.errorbar(x, y, yerr=np.where(np.isfinite(e), e, 0.0), capsize=1.5,
                                   color=color(p), marker=marker(p), ms=4, lw=0.8,
                                   ls=RULE_STYLE[rule]["ls"], mfc=RULE_STYLE[rule]["mfc"],
                                   label=f"{NAMES.get(p, p)}, {rule}")
                cont.lines[0].set_gid(f"{name}:{p}:{rule}")
        for rule in rules:
            y = ds["modes_maxwell_count"].sel(prep=p, alpha=al, contact_rule=rule).values
            ln, = d.plot(x, y, color=color(p), ls=":", lw=0.8, marker=marker(p), ms=2.5,
                         mfc=RULE_STYLE[rule]["mfc"])
            ln.set_gid(f"maxwell_count:{p}:{rule}")
    xl = "α / α_c" if scaled else "α (deg)"
    a.set_xlabel("ω / ω_0"); a.set_ylabel("D(ω) (per dof, 1/ω_0)")
    a.set_title("(a) low-frequency density of states")
    a.legend(fontsize=5.5, ncol=2, loc="lower right")
    b.set_xlabel(xl); b.set_ylabel("ω* / ω_0")
    b.set_title("(b) ω*: end of the Debye regime (D/ω < 0.8 max)")
    soft = float(ds.attrs.get("modes_soft_omega", np.nan))
    c.set_xlabel(xl); c.set_ylabel("share of the modes")
    c.set_title(f"(c) soft modes, 0 < ω < {soft:g} ω_0")
    d.set_xlabel(xl); d.set_ylabel("modes")
    d.set_title("(d) zero modes; dotted: rigidity count 3N - constraints")
    b.legend(fontsize=6, loc="best")
    return fig, axes


def fig7_modes(ds):
    """Figure 7 of the summary ``ds`` (see the module's docstring); returns the Figure."""
    fig, _ = draw_fig7(ds)
    return fig
