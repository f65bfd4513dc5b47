"""The unjamming angle alpha_c from the outcomes of many preparations.

For each preparation and angle, the fraction f(alpha) of seeds that reached a static layer.
alpha_c is where f falls below one half, found by linear interpolation between the last
angle with f >= 1/2 and the first angle above it with f < 1/2; the transition width is
the distance between the last angle where every seed stopped (f = 1) and the first angle
where none did (f = 0) (NaN when either is not bracketed by the scan).
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..datasets import stamp
from ..io import attrs, read_netcdf


def static_fraction(outcomes):
    """outcomes: iterable of (prep, alpha, seed, outcome) -> Dataset of counts and fraction."""
    rows = list(outcomes)
    preps = sorted({r[0] for r in rows})
    alphas = sorted({float(r[1]) for r in rows})
    n_static = np.zeros((len(preps), len(alphas)))
    n_total = np.zeros_like(n_static)
    for prep, alpha, _seed, outcome in rows:
        i, j = preps.index(prep), alphas.index(float(alpha))
        n_total[i, j] += 1
        n_static[i, j] += outcome == "static"
    with np.errstate(invalid="ignore", divide="ignore"):
        frac = np.where(n_total > 0, n_static / np.maximum(n_total, 1), np.nan)
    ds = xr.Dataset(
        {"n_static": (("prep", "alpha"), n_static, attrs("1", "layers that reached static equilibrium")),
         "n_runs": (("prep", "alpha"), n_total, attrs("1", "layers prepared")),
         "static_fraction": (("prep", "alpha"), frac, attrs("1", "fraction of seeds reaching a static layer"))},
        coords={"prep": ("prep", preps), "alpha": ("alpha", alphas, attrs("degree", "substrate tilt angle"))})
    ac = np.full(len(preps), np.nan)
    width = np.full(len(preps), np.nan)
    for i in range(len(preps)):
        ac[i], width[i] = critical_angle(np.array(alphas), frac[i])
    ds["alpha_c"] = ("prep", ac, attrs("degree", "unjamming angle: static fraction falls below 1/2"))
    ds["transition_width"] = ("prep", width, attrs("degree", "width of the partial-convergence range"))
    return stamp(ds, "AlphaC")


def critical_angle(alphas, frac):
    """(alpha_c, width) from f(alpha); see the module docstring."""
    ok = np.isfinite(frac)
    a, f = alphas[ok], frac[ok]
    ac = np.nan
    for k in range(len(a) - 1):
        if f[k] >= 0.5 and f[k + 1] < 0.5:
            ac = a[k] + (f[k] - 0.5) / (f[k] - f[k + 1]) * (a[k + 1] - a[k])
            break
    width = np.nan
    full = np.flatnonzero(f >= 1.0)
    none = np.flatnonzero(f <= 0.0)
    if full.size and none.size:
        last_full = a[full].max()
        above = a[none][a[none] > last_full]
        if above.size:
            width = above.min() - last_full
    return ac, width


def scan_from_files(paths):
    rows = []
    for p in paths:
        ds = read_netcdf(p)
        rows.append((ds.attrs["prep"], ds.attrs["alpha"], ds.attrs["seed"], ds.attrs["outcome"]))
    return static_fraction(rows)


# ------------------------------------------------------------------ the adaptive scan
# One round of the scan is a pure function of every outcome so far: the angles of the next
# round (each run with every seed of the scan) and the scan's status. Angles are degrees.
#: statuses after which the scan runs no more layers
DONE = ("converged", "no_static", "no_flowing", "max_rounds")


def snap(alpha, grid):
    """``alpha`` rounded to the nearest multiple of ``grid`` (degrees), as a float with no
    rounding noise (so that its wildcard is short: 17.25, not 17.250000001)."""
    return round(round(float(alpha) / grid) * grid, 6)


def fractions_by_angle(counts):
    """{alpha: static fraction} from {alpha: (n_static, n_runs)}, angles sorted."""
    return {float(a): n_s / n_r for a, (n_s, n_r) in sorted(counts.items(), key=lambda kv: float(kv[0]))
            if n_r > 0}


def next_angles(counts, *, resolution, grid, max_alpha=45.0, round_index=0, max_rounds=8):
    """(next angles, status, widened) of the scan after the outcomes ``counts``
    {alpha: (n_static, n_runs)} of all its rounds so far (round ``round_index``, from 0).

    - Bracket: the lowest angle must have every seed static and the highest every seed
      flowing. If not, the bracket is widened by its own width (at least ``resolution``):
      down to 0 deg, up to the largest multiple of ``grid`` below ``max_alpha``;
      ``widened`` says which end ("low", "high"). Nothing static at 0 deg: status
      ``no_static``; something static at the upper cap: ``no_flowing``.
    - Bisect: between the first angle with f >= 1/2 followed by an angle with f < 1/2
      (the crossing of :func:`critical_angle`), the midpoint snapped to ``grid``, until the
      two are at most ``resolution`` apart (``converged``).
    - A round beyond ``max_rounds - 1`` proposes nothing: ``max_rounds``.
    """
    f = fractions_by_angle(counts)
    if not f:
        raise ValueError("the scan has no outcomes")
    a = sorted(f)
    lo, hi = a[0], a[-1]
    cap = math.floor((max_alpha - 1e-9) / grid) * grid
    step = max(hi - lo, resolution)
    proposal, widened, status = [], [], "running"
    if f[lo] < 1.0:
        if lo <= 0.0:
            if f[lo] <= 0.0:
                return [], "no_static", []
        else:
            proposal.append(snap(max(0.0, lo - step), grid))
            widened.append("low")
    if f[hi] > 0.0:
        if hi >= cap:
            if not proposal:
                return [], "no_flowing", []
        else:
            proposal.append(snap(min(cap, hi + step), grid))
            widened.append("high")
    if not proposal:
        ok = [k for k in range(len(a) - 1) if f[a[k]] >= 0.5 and f[a[k + 1]] < 0.5]
        if not ok:  # f(0) in (0, 1/2): static seeds only at 0 deg
            return [], "converged", []
        a_lo, a_hi = a[ok[0]], a[ok[0] + 1]
        mid = snap(0.5 * (a_lo + a_hi), grid)
        if a_hi - a_lo <= resolution + 1e-9 or mid in f:
            return [], "converged", []
        proposal = [mid]
    proposal = sorted(set(p for p in proposal if p not in f))
    if not proposal:
        return [], "converged", []
    if round_index + 1 >= max_rounds:
        return [], "max_rounds", widened
    return proposal, status, widened


def scan_round(previous, layers, *, prep, round_index, resolution, grid, max_alpha=45.0,
               max_rounds=8):
    """The state of the scan of one preparation after round ``round_index``: ``previous``
    (the state after the round before, or None for round 0) plus the outcomes ``layers``
    [(alpha, seed, outcome)] of this round. A dict (written as JSON by ``incline
    alpha-c-round``): counts {alpha: [n_static, n_runs]}, the next round's angles, the
    status, every widening, and alpha_c so far (NaN when not bracketed)."""
    counts = {float(a): list(c) for a, c in (previous or {}).get("counts", {}).items()}
    for alpha, _seed, outcome in layers:
        c = counts.setdefault(float(alpha), [0, 0])
        c[0] += outcome == "static"
        c[1] += 1
    nxt, status, widened = next_angles(counts, resolution=resolution, grid=grid,
                                       max_alpha=max_alpha, round_index=round_index,
                                       max_rounds=max_rounds)
    f = fractions_by_angle(counts)
    ac, width = critical_angle(np.array(list(f)), np.array(list(f.values())))
    return {
        "prep": prep,
        "round": int(round_index),
        "counts": {f"{a:g}": counts[a] for a in sorted(counts)},
        "next": nxt,
        "status": status,
        "widened": list((previous or {}).get("widened", []))
        + [f"round {round_index}: {w}" for w in widened],
        "alpha_c": None if math.isnan(ac) else float(ac),
        "transition_width": None if math.isnan(width) else float(width),
    }
