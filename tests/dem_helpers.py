"""Small systems shared by the DEM tests."""
import math

import numpy as np

from incline.dem import grains
from incline.dem.engine import Simulation
from incline.dem.params import ContactModel


def rain_layer(n=150, L=20.0, seed=0, alpha=0.0, model=None, pitch=1.25, y0=2.5):
    """Grains at rest on a regular lattice above a rough substrate (not yet settled)."""
    rng = np.random.default_rng(seed)
    xs, ys, rs, ms = grains.substrate(rng, L)
    d = grains.draw_diameters(rng, n)
    ncol = int(L / pitch)
    k = np.arange(n)
    x = (k % ncol + 0.5) * L / ncol
    y = y0 + (k // ncol) * pitch
    sim = Simulation(np.r_[xs, x], np.r_[ys, y], np.r_[rs, d / 2], np.r_[ms, grains.masses(d)],
                     np.r_[np.ones(len(xs)), np.zeros(n)], L, model or ContactModel(), alpha)
    return sim


def naive_pairs(x, y, radius, fixed, L, cut_extra):
    """O(N^2) reference of the Verlet list (pairs i<j, not both fixed)."""
    out = set()
    n = len(x)
    for i in range(n):
        for j in range(i + 1, n):
            if fixed[i] and fixed[j]:
                continue
            dx = x[j] - x[i]
            dx -= L * round(dx / L)
            dy = y[j] - y[i]
            if math.hypot(dx, dy) < radius[i] + radius[j] + cut_extra:
                out.add((i, j))
    return out
