"""Grain sizes, masses and the rough substrate.

Diameters: uniform in [d_min, d_max] <d> by default (0.8-1.2, mean exactly <d> = 1), the
moderate polydispersity (+-20 %) commonly used to prevent 2D crystallisation; a
``"bidisperse"`` option is also provided. Masses are proportional to d^2 (discs of one
density) and normalised by the distribution's exact second moment, so that <m> = 1 in
expectation whatever N (not by the sample mean, which would make masses depend on N).
Moment of inertia: I = m R^2 / 2 (uniform disc).

Substrate: one row of fixed discs drawn from the same size distribution, their centres
evenly spaced along the period (spacing L / n_sub with n_sub = round(L / <d>)), each
resting on the line y = 0 (centre at y = R). Size differences and gaps make it rough.
Its roughness can be changed: ``spacing`` (in <d>, default 1) sets n_sub = round(L /
spacing), so the spacing is the nearest to it that divides the period, and ``d_scale``
(default 1) multiplies the base discs' diameters (drawn from the grains' distribution);
the defaults give the base above bit for bit.
"""
from __future__ import annotations

import numpy as np

from .. import config as C

DISTRIBUTIONS = ("uniform", "bidisperse")


def check_distribution(kind: str, d_min: float, d_max: float):
    if kind not in DISTRIBUTIONS:
        raise ValueError(f"size distribution {kind!r} unknown; allowed: {DISTRIBUTIONS}")
    if not (0 < d_min <= d_max):
        raise ValueError(f"diameters: need 0 < d_min <= d_max, got d_min={d_min}, d_max={d_max}")
    if abs(0.5 * (d_min + d_max) - 1.0) > 1e-12:
        raise ValueError(f"diameters: (d_min + d_max)/2 must be 1 (the unit <d>), got {0.5*(d_min+d_max)}")


def second_moment(kind: str, d_min: float, d_max: float) -> float:
    """<d^2> of the distribution (exact)."""
    if kind == "uniform":
        return (d_max ** 3 - d_min ** 3) / (3.0 * (d_max - d_min)) if d_max > d_min else d_min ** 2
    return 0.5 * (d_min ** 2 + d_max ** 2)


def draw_diameters(rng: np.random.Generator, n: int, kind: str = "uniform",
                   d_min: float = C.DEFAULT_D_MIN, d_max: float = C.DEFAULT_D_MAX) -> np.ndarray:
    check_distribution(kind, d_min, d_max)
    if kind == "uniform":
        return rng.uniform(d_min, d_max, n)
    return np.where(rng.random(n) < 0.5, d_min, d_max)


def masses(d: np.ndarray, kind: str = "uniform", d_min: float = C.DEFAULT_D_MIN,
           d_max: float = C.DEFAULT_D_MAX) -> np.ndarray:
    return d ** 2 / second_moment(kind, d_min, d_max)


def substrate(rng: np.random.Generator, L: float, kind: str = "uniform",
              d_min: float = C.DEFAULT_D_MIN, d_max: float = C.DEFAULT_D_MAX,
              spacing: float = 1.0, d_scale: float = 1.0):
    """(x, y, radius, mass) of the fixed rough base (see module docstring); lengths in <d>."""
    n_sub = max(3, int(round(L / spacing)))
    d = draw_diameters(rng, n_sub, kind, d_min, d_max) * d_scale
    x = (np.arange(n_sub) + 0.5) * (L / n_sub)
    r = 0.5 * d
    return x, r.copy(), r, masses(d, kind, d_min, d_max)
