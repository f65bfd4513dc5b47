"""Per-mode and per-layer quantities of a spectrum, from ``omega_sq`` (ascending, units
g / <d>) and the orthonormal mass-weighted eigenvectors ``e`` (columns, dofs ``(x, y,
phi)`` grain after grain; :mod:`.dynamical`). Frequencies ``omega = sqrt(omega_sq)`` are
measured in units of ``omega_0 = sqrt(kn / <m>)`` wherever a grid is involved.
"""
from __future__ import annotations

import numpy as np


def grain_weights(e: np.ndarray) -> np.ndarray:
    """Per grain and mode, the share ``p_g = sum over its 3 dofs of e^2`` (n_grains, modes)."""
    e2 = e * e
    return e2[0::3] + e2[1::3] + e2[2::3]


def participation_ratio(e: np.ndarray) -> np.ndarray:
    """``PR = (sum_g p_g)^2 / (n_g sum_g p_g^2)`` per mode: 1 for a mode spread evenly over
    all grains, 1 / n_g for a mode on one grain."""
    p = grain_weights(e)
    return p.sum(0) ** 2 / (p.shape[0] * (p * p).sum(0))


def rotational_fraction(e: np.ndarray) -> np.ndarray:
    """Share of a mode's kinetic energy in the grains' rotations, ``sum e_phi^2 / sum e^2``
    (0: purely translational, 1: purely rotational)."""
    e2 = e * e
    return e2[2::3].sum(0) / e2.sum(0)


def classify(omega_sq, scale, zero_tol, negative_tol):
    """Masks (zero, negative, positive) of the eigenvalues: zero where ``|omega_sq| <=
    zero_tol scale``, negative below ``-negative_tol scale``, positive above ``zero_tol scale``."""
    w = np.asarray(omega_sq, float)
    zero = np.abs(w) <= zero_tol * scale
    neg = w < -negative_tol * scale
    return zero, neg, (w > zero_tol * scale)


def dos_edges(bin_width, omega_max):
    """Bin edges of D(omega), units of omega_0."""
    n = int(round(omega_max / bin_width))
    return np.linspace(0.0, n * bin_width, n + 1)


def density_of_states(omega, n_dof, edges, omega_top=np.inf):
    """``D(omega) = dN / domega / n_dof`` on the bins ``edges`` (units of omega_0) from the
    positive frequencies ``omega`` (units of omega_0); ``n_dof`` counts every mode, so the
    integral of D is the positive modes' share. Bins reaching above ``omega_top`` (the
    highest computed mode, for a partial spectrum) are NaN."""
    counts, _ = np.histogram(omega, bins=edges)
    d = counts / (n_dof * np.diff(edges))
    d = d.astype(float)
    d[edges[1:] > omega_top] = np.nan
    return d


def omega_star(dos, edges, smooth, fraction):
    """End of the 2D Debye regime, units of omega_0: the reduced DOS ``D(omega)/omega`` is
    constant under the Debye law (D ~ omega); after a running mean over ``smooth`` bins,
    omega* is the first bin centre above its maximum where it has fallen below ``fraction``
    of that maximum (D turning from ~ omega to its plateau). NaN when no mode is positive or
    the fall lies beyond the computed bins (a partial spectrum; NaN bins at the top)."""
    centres = 0.5 * (edges[1:] + edges[:-1])
    red = dos / centres
    finite = np.isfinite(red)
    nv = int(np.argmin(finite)) if not finite.all() else red.size   # leading finite bins
    if nv < smooth or not (red[:nv] > 0).any():
        return float("nan")
    r = np.convolve(red[:nv], np.ones(smooth) / smooth, mode="valid")
    i = int(np.argmax(r))
    below = np.flatnonzero(r[i:] < fraction * r[i])
    if below.size == 0:
        return float("nan")
    return float(centres[i + below[0] + smooth // 2])


def static_response(omega_sq, e, mass, f, positive):
    """Displacements ``u`` solving ``K u = f`` through the modes: ``u = M^-1/2 sum_k e_k
    (e_k . M^-1/2 f) / omega_k^2`` over the modes of mask ``positive`` (the others carry
    no static load)."""
    s = 1.0 / np.sqrt(mass)
    ek = e[:, positive]
    return s * (ek @ ((ek.T @ (s * f)) / omega_sq[positive]))
