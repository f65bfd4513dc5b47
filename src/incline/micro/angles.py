"""Contact-angle distribution P(psi), its Fourier fit and its characteristic angles.

Convention (docs/conventions.md): psi is the angle of a contact normal from +n (n_hat = -y_hat,
into the layer) positive towards +t (t_hat = +x, downhill), in degrees, modulo 180:
``psi = atan2(nx, -ny) mod 180``. A vertical contact has psi = 0, a contact along the slope
psi = 90, and psi in (0, 90) is a normal that leans downhill when followed into the layer.

Fourier fit. For an undirected angle only even multiples of psi are periodic, so the fit
"up to order K" (K even, default 4) is

    P(psi) = (1 / 180) [1 + sum_{k = 2, 4, .., K} (a_k cos(k psi) + b_k sin(k psi))]   (per degree)

with psi in radians inside the cosines. The coefficients are the projections of the
empirical distribution, a_k = 2 <cos k psi>, b_k = 2 <sin k psi> over the contacts: by
orthogonality this is the least-squares fit of the truncated series to the distribution
(the limit of a fit to the histogram as its bins shrink), independent of the binning.

Characteristic angles: the local maxima (lobes) and minima (troughs) of the fitted curve
on the circle [0, 180), found from the sign changes of its derivative on a fine grid and
polished by Newton steps. With K = 4 there are at most two of each; with K > 4 the two
highest maxima and the two lowest minima are kept. Missing ones (a fit with a single lobe,
or an isotropic fit) are NaN.
"""
from __future__ import annotations

import numpy as np

from . import defaults

ISOTROPY_TOL = 1e-9      # below this coefficient norm the fit has no lobes (all NaN)
_GRID = 3600             # grid points on [0, pi) for the sign changes of P'


def contact_angle(nx, ny):
    """psi in degrees in [0, 180) of normals (nx, ny) in the simulation frame."""
    psi = np.degrees(np.arctan2(np.asarray(nx, float), -np.asarray(ny, float)))
    psi = np.mod(psi, 180.0)
    return np.where(psi >= 180.0, 0.0, psi)


def psi_bins(n_bins: int):
    """Bin centres and edges of P(psi): centres 0, w, 2w, .. (w = 180 / n_bins), the first
    bin wrapping around 0 ([-w/2, w/2) modulo 180), so that the axes n and t are bin
    centres whenever n_bins is even."""
    w = 180.0 / n_bins
    centres = np.arange(n_bins) * w
    return centres, np.arange(n_bins + 1) * w - w / 2


def angle_histogram(psi, n_bins: int = defaults.PSI_BINS, weights=None) -> np.ndarray:
    """Probability density of psi (per degree) on the bins of :func:`psi_bins`, optionally
    with a weight per angle."""
    w = 180.0 / n_bins
    k = np.floor(np.mod(np.asarray(psi, float) + w / 2, 180.0) / w).astype(np.int64) % n_bins
    counts = np.bincount(k, weights=weights, minlength=n_bins).astype(float)
    total = counts.sum()
    if total == 0:
        return np.full(n_bins, np.nan)
    return counts / (total * w)


def harmonics(order: int = defaults.FOURIER_ORDER) -> np.ndarray:
    """The multiples k = 2, 4, .., order of the fit."""
    if order < 2 or order % 2:
        raise ValueError(f"Fourier order must be an even integer >= 2, got {order}")
    return np.arange(2, order + 1, 2)


def fourier_coefficients(psi, order: int = defaults.FOURIER_ORDER, weights=None):
    """(a_k, b_k) for k in :func:`harmonics` from angles psi in degrees (module docstring),
    optionally with a weight per angle (weighted means)."""
    k = harmonics(order)
    psi = np.radians(np.asarray(psi, float))
    if psi.size == 0:
        return np.full(k.size, np.nan), np.full(k.size, np.nan)
    wt = np.ones(psi.size) if weights is None else np.asarray(weights, float)
    arg = k[:, None] * psi[None, :]
    return 2.0 * (np.cos(arg) @ wt) / wt.sum(), 2.0 * (np.sin(arg) @ wt) / wt.sum()


def fourier_curve(psi_deg, a, b, order: int = defaults.FOURIER_ORDER) -> np.ndarray:
    """The fitted density P(psi) per degree at angles ``psi_deg``."""
    k = harmonics(order)
    arg = k[:, None] * np.radians(np.asarray(psi_deg, float))[None, :]
    return (1.0 + a @ np.cos(arg) + b @ np.sin(arg)) / 180.0


def _derivatives(psi, a, b, k):
    arg = k[:, None] * psi[None, :]
    c, s = np.cos(arg), np.sin(arg)
    d1 = (k * b) @ c - (k * a) @ s
    d2 = -(k * k * a) @ c - (k * k * b) @ s
    return d1, d2


def characteristic_angles(a, b, order: int = defaults.FOURIER_ORDER):
    """(lobes, troughs): two angles each in degrees in [0, 180), ascending, NaN-padded.

    Lobes are local maxima of the fitted P(psi), troughs local minima (module docstring).
    """
    a = np.asarray(a, float); b = np.asarray(b, float)
    k = harmonics(order)
    nan2 = np.full(2, np.nan)
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        return nan2, nan2.copy()
    if np.sqrt(np.sum(a * a + b * b)) < ISOTROPY_TOL:
        return nan2, nan2.copy()
    grid = np.arange(_GRID) * (np.pi / _GRID)
    d1, _ = _derivatives(grid, a, b, k)
    nxt = np.roll(d1, -1)
    down = (d1 > 0) & (nxt <= 0)          # P' from + to -: a maximum in [grid, grid + step]
    up = (d1 < 0) & (nxt >= 0)
    out = []
    for mask in (down, up):
        i = np.flatnonzero(mask)
        g0, g1 = grid[i], grid[i] + np.pi / _GRID
        f0, f1 = d1[i], nxt[i]
        root = g0 - f0 * (g1 - g0) / np.where(f1 != f0, f1 - f0, 1.0)
        for _ in range(4):                   # Newton on P'
            f, fp = _derivatives(root, a, b, k)
            step = np.where(fp != 0, f / np.where(fp != 0, fp, 1.0), 0.0)
            root = root - np.clip(step, -np.pi / _GRID, np.pi / _GRID)
        deg = np.mod(np.degrees(root), 180.0)
        out.append(deg)
    lobes, troughs = out
    lobes = _keep_two(lobes, a, b, order, highest=True)
    troughs = _keep_two(troughs, a, b, order, highest=False)
    return lobes, troughs


def _keep_two(angles, a, b, order, highest):
    out = np.full(2, np.nan)
    if angles.size == 0:
        return out
    angles = np.unique(np.round(angles, 9) % 180.0)
    if angles.size > 2:
        val = fourier_curve(angles, a, b, order)
        pick = np.argsort(-val if highest else val, kind="stable")[:2]
        angles = angles[pick]
    angles = np.sort(angles)
    out[:angles.size] = angles
    return out
