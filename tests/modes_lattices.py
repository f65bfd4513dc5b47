"""Free periodic lattices of identical discs as Layer datasets (no substrate), and their
analytic Bloch dynamical matrices, for the tests of ``incline.modes``.

Periodic along x through the Layer's period ``L``; along y the contacts across the top /
bottom edge are listed explicitly with their true normals. Every contact touches (no
overlap), so the unstressed lattice has no geometric term (``fn = ft = 0``) unless forces
are given.
"""
from __future__ import annotations

import numpy as np

from incline.layer import make_layer_dataset


def lattice_layer(kind, nx, ny, *, a=1.0, kn=1000.0, kt=500.0, fn=None, ft=None, jitter=0.0,
                  seed=0):
    """A square (``kind="square"``) or triangular (``"hex"``, ``ny`` even) lattice of
    ``nx * ny`` discs of diameter ``a`` and mass 1. Returns (Layer dataset, Lx, Ly)."""
    if kind == "square":
        row_h, shift = a, 0.0
        bonds = [(0, 1, 1), (1, 0, 0)]           # (drow, dcol for an even row, for an odd row)
    elif kind == "hex":
        if ny % 2:
            raise ValueError("hex lattice needs an even number of rows")
        row_h, shift = a * np.sqrt(3.0) / 2.0, 0.5 * a
        bonds = [(0, 1, 1), (1, -1, 0), (1, 0, 1)]
    else:
        raise ValueError(kind)
    Lx, Ly = nx * a, ny * row_h
    r, c = np.divmod(np.arange(nx * ny), nx)
    x = c * a + shift * (r % 2)
    y = r * row_h + 1.0
    rng = np.random.default_rng(seed)
    x = x + rng.uniform(-jitter, jitter, x.size)
    y = y + rng.uniform(-jitter, jitter, y.size)
    ci, cj = [], []
    for g in range(nx * ny):
        for dr, dc_even, dc_odd in bonds:
            dc = dc_even if r[g] % 2 == 0 else dc_odd
            if dr == 0 and dc == 0:
                continue
            ci.append(g)
            cj.append(((r[g] + dr) % ny) * nx + (c[g] + dc) % nx)
    ci, cj = np.array(ci), np.array(cj)
    lx = x[cj] - x[ci]; lx -= Lx * np.rint(lx / Lx)
    ly = y[cj] - y[ci]; ly -= Ly * np.rint(ly / Ly)
    d = np.hypot(lx, ly)
    C = ci.size
    fn = np.zeros(C) if fn is None else np.broadcast_to(fn, C).astype(float)
    ft = np.zeros(C) if ft is None else np.broadcast_to(ft, C).astype(float)
    N = x.size
    ds = make_layer_dataset(x, y, np.full(N, 0.5 * a), np.ones(N), np.zeros(N), ci, cj,
                            lx / d, ly / d, fn, ft, alpha=0.0, mu=0.5, kn=kn, kt=kt, L=Lx,
                            dt=1e-3, seed=seed, prep="test", outcome="static", h=Ly)
    return ds, Lx, Ly


def bloch_matrix(kind, k, *, a=1.0, kn=1000.0, kt=500.0, m=1.0):
    """The 3x3 Hermitian dynamical matrix at wavevector k of the unstressed lattice,
    derived by hand (docs/modes.md): for each bond direction n (t = (-n_y, n_x)) with
    c = cos(k.delta), s = sin(k.delta),

        K_uu += 2 kn (1 - c) n n^T + 2 kt (1 - c) t t^T
        K_uphi += 2 i R kt s t,        K_phiphi += 2 kt R^2 (1 + c)

    and D = M^-1/2 K M^-1/2 with M = diag(m, m, m R^2 / 2)."""
    R = 0.5 * a
    if kind == "square":
        dirs = [(1.0, 0.0), (0.0, 1.0)]
    else:
        dirs = [(1.0, 0.0), (0.5, np.sqrt(3.0) / 2.0), (-0.5, np.sqrt(3.0) / 2.0)]
    K = np.zeros((3, 3), complex)
    for n in dirs:
        n = np.array(n); t = np.array([-n[1], n[0]])
        th = a * (k @ n)
        c, s = np.cos(th), np.sin(th)
        K[:2, :2] += 2 * kn * (1 - c) * np.outer(n, n) + 2 * kt * (1 - c) * np.outer(t, t)
        K[:2, 2] += 2j * R * kt * s * t
        K[2, :2] += -2j * R * kt * s * t
        K[2, 2] += 2 * kt * R ** 2 * (1 + c)
    w = 1.0 / np.sqrt(np.array([m, m, m * R * R / 2]))
    return w[:, None] * K * w[None, :]


def analytic_spectrum(kind, nx, ny, Lx, Ly, **kw):
    """omega^2 of every mode on the periodic k-grid k = 2 pi (i / Lx, j / Ly), sorted."""
    out = []
    for i in range(nx):
        for j in range(ny):
            k = 2 * np.pi * np.array([i / Lx, j / Ly])
            out.append(np.linalg.eigvalsh(bloch_matrix(kind, k, **kw)))
    return np.sort(np.concatenate(out))
