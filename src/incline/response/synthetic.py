"""Hand-built packings with known properties, for tests and benchmarks of the response.

Both return Layer datasets (docs/conventions.md), built with :func:`incline.layer.make_layer_dataset`.

* :func:`triangular_stack`: equal discs (radius 1/2, mass 1) on a fixed row, rows ``ay``
  apart and grains ``ax`` apart in a row, every other row shifted by ``ax/2``. With
  ``ax > 1`` only the diagonal pairs touch (centre distance ``dc < 1``), so each grain rests
  on two grains below, and the frictionless forces that balance gravity
  ``g (sin alpha, -cos alpha)`` are unique and exact: a grain of row ``m`` (of ``M``) carries
  ``c_m = M - m + 1`` weights, split on its two lower contacts.
* :func:`jittered_packing`: a triangular lattice of polydisperse, jittered discs whose
  overlapping pairs are the contacts, with ``fn = kn * overlap`` and random tangential
  forces, some of them at the Coulomb limit. The forces are *not* balanced: it exercises
  the linear algebra (and the benchmark), not the physics of a static layer.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from ..layer import make_layer_dataset


def triangular_stack(ncol=12, nrow=8, *, ax=1.1, dc=0.99, alpha=0.0, kn=1000.0, kt=500.0,
                     mu=0.5, seed=0, prep="hand"):
    """Frictionless triangular stack in exact equilibrium under gravity (module docstring)."""
    ay = np.sqrt(dc * dc - 0.25 * ax * ax)
    a = np.deg2rad(alpha)
    if np.tan(a) >= ay / (0.5 * ax):
        raise ValueError("alpha too large for a frictionless stack to stand")
    L = ncol * ax
    x, y = [], []
    for m in range(nrow + 1):
        x.append((np.arange(ncol) + 0.5 * (m % 2)) * ax)
        y.append(np.full(ncol, m * ay))
    x = np.concatenate(x); y = np.concatenate(y)
    N = x.size
    radius = np.full(N, 0.5); mass = np.ones(N)
    fixed = np.r_[np.ones(ncol), np.zeros(N - ncol)]
    ci, cj, fn = [], [], []
    nL = np.array([0.5 * ax, ay]) / dc     # normal from the lower-left grain
    nR = np.array([-0.5 * ax, ay]) / dc    # from the lower-right grain
    A = np.column_stack([nL, nR])
    for m in range(1, nrow + 1):
        c = nrow - m + 1
        fL, fR = np.linalg.solve(A, c * np.array([-np.sin(a), np.cos(a)]))
        for k in range(ncol):
            j = m * ncol + k
            # lower neighbours: row m-1 at x - ax/2 and x + ax/2
            shift = m % 2   # odd rows are shifted right by ax/2
            kl = (k + shift - 1) % ncol
            kr = (k + shift) % ncol
            for kk, f in ((kl, fL), (kr, fR)):
                ci.append((m - 1) * ncol + kk); cj.append(j); fn.append(f)
    ci = np.array(ci); cj = np.array(cj); fn = np.array(fn)
    lx = x[cj] - x[ci]; lx -= L * np.rint(lx / L)
    ly = y[cj] - y[ci]
    d = np.hypot(lx, ly)
    return make_layer_dataset(x, y, radius, mass, fixed, ci, cj, lx / d, ly / d, fn,
                              np.zeros_like(fn), alpha=alpha, mu=mu, kn=kn, kt=kt, L=L,
                              dt=1e-3, seed=seed, prep=prep, outcome="static")


def jittered_packing(ncol=20, nrow=10, *, seed=0, spacing=0.98, jitter=0.01, poly=0.02,
                     kn=1000.0, kt=500.0, mu=0.5, frac_sliding=0.1, alpha=0.0, prep="test"):
    """Disordered test packing with unbalanced forces (see module docstring)."""
    rng = np.random.default_rng(seed)
    ay = spacing * np.sqrt(3.0) / 2.0
    L = ncol * spacing
    x = np.concatenate([(np.arange(ncol) + 0.5 * (m % 2)) * spacing for m in range(nrow + 1)])
    y = np.concatenate([np.full(ncol, m * ay) for m in range(nrow + 1)])
    N = x.size
    fixed = np.r_[np.ones(ncol), np.zeros(N - ncol)]
    mob = fixed == 0
    x[mob] += rng.uniform(-jitter, jitter, mob.sum())
    y[mob] += rng.uniform(-jitter, jitter, mob.sum())
    x = np.mod(x, L)
    radius = 0.5 * (1.0 + rng.uniform(-poly, poly, N))
    mass = (2.0 * radius) ** 2
    ybox = y.max() + 10.0
    tree = cKDTree(np.column_stack([x, y - y.min()]), boxsize=[L, 2 * ybox])
    pairs = np.array(sorted(tree.query_pairs(2.0 * radius.max())), dtype=np.int64).reshape(-1, 2)
    ci, cj = pairs[:, 0], pairs[:, 1]
    lx = x[cj] - x[ci]; lx -= L * np.rint(lx / L)
    ly = y[cj] - y[ci]
    d = np.hypot(lx, ly)
    delta = radius[ci] + radius[cj] - d
    keep = (delta > 0) & ~((fixed[ci] == 1) & (fixed[cj] == 1))
    ci, cj, lx, ly, d, delta = ci[keep], cj[keep], lx[keep], ly[keep], d[keep], delta[keep]
    fn = kn * delta
    mob_frac = rng.uniform(-0.8, 0.8, fn.size)
    slide = rng.random(fn.size) < frac_sliding
    mob_frac[slide] = np.where(rng.random(slide.sum()) < 0.5, -1.0, 1.0)
    ft = mob_frac * mu * fn
    return make_layer_dataset(x, y, radius, mass, fixed, ci, cj, lx / d, ly / d, fn, ft,
                              alpha=alpha, mu=mu, kn=kn, kt=kt, L=L, dt=1e-3, seed=seed,
                              prep=prep, outcome="static")
