"""Load points: grains close to the free surface, spread along the slope, chosen from the seed.

Choice (reproducible: the same layer, seed and options give the same grains):

1. Eligible grains are mobile grains with at least ``min_contacts`` (default 2) contacts
   that belong to a cluster of the contact network touching the substrate
   (:func:`load_path_grains`): a force on any other grain has no path to the substrate.
2. The period ``[0, L)`` is cut into ``n_loads`` equal bins, shifted by a random offset
   drawn from ``seed``; so the loads are spread along the slope at least about
   ``L / n_loads`` apart on average, and every bin holds at most one load.
3. In each bin, the candidates are the eligible grains at the chosen depth below the free
   surface; one of them is drawn at random (seeded). A bin without candidates gives no load.
   The depth is that of the grain's top ``y + r`` below the **local surface**, the highest
   top of a mobile grain within ``SURFACE_WINDOW`` = 1 <d> of the grain along t (a window
   2 <d> wide, the bins of the layer's free surface, :mod:`incline.layer`):

   * default, ``depth_min <= depth <= depth_max`` with ``LOAD_DEPTH_MIN = 1.5`` and
     ``LOAD_DEPTH_MAX = 3.0`` <d>: the second to fourth layer of grains under the surface
     (centres about 2-3.5 <d> deep, 0.1-0.15 h at h = 23 <d>);
   * ``surface_tol=s`` (the former rule, kept): the grains whose top lies within ``s`` of
     the highest top **in the bin**: the top layer of grains (``s = 0.5``).

Why below the top layer. The force ``F0 = 1 <m> g`` is the weight of an average grain; at
theta = +-60 deg its tangential part, 0.87 <m> g, must be carried by friction on the load
grain's contacts. A grain of the top layer is held by contact forces of about its own
weight, so its contacts (and those of its neighbours) are pushed past the Coulomb cone
(``mu = 0.5``) or opened: the dynamic relaxation then slides and the response is neither
linear in F0 nor reversible, which the paper's F0 is meant to ensure. Contact forces grow
with depth like the weight above; from the second layer of grains on, the linear solve
counts (almost) no contact pushed past the cone or opened (``n_would_slip``,
``n_would_open``; measured in docs/response.md) and the DEM relaxation agrees with it.

The paper averages 120-150 loads over about 10 layers: 12 per layer by default.
"""
from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

DEFAULT_N_LOADS = 12
SURFACE_TOL = 0.5      # <d>: the top layer of grains of the former rule (``surface_tol``)
SURFACE_WINDOW = 1.0   # <d>: half-width along t of the window of the local surface
LOAD_DEPTH_MIN = 1.5   # <d>: default band of the load grain's top below the local surface
LOAD_DEPTH_MAX = 3.0   # <d>
MIN_CONTACTS = 2


def contact_counts(n_grains, contact_i, contact_j) -> np.ndarray:
    """Number of contacts of every grain."""
    return (np.bincount(np.asarray(contact_i, np.int64), minlength=n_grains)
            + np.bincount(np.asarray(contact_j, np.int64), minlength=n_grains))


def load_path_grains(fixed, contact_i, contact_j) -> np.ndarray:
    """Mask of the mobile grains whose contact cluster includes a substrate grain."""
    fixed = np.asarray(fixed).astype(bool)
    N = fixed.size
    ci = np.asarray(contact_i, np.int64); cj = np.asarray(contact_j, np.int64)
    g = coo_matrix((np.ones(ci.size), (ci, cj)), shape=(N, N))
    _, lab = connected_components(g, directed=False)
    grounded = np.zeros(lab.max() + 1 if N else 0, bool)
    grounded[lab[fixed]] = True
    return grounded[lab] & ~fixed


def local_surface(x, y, radius, fixed, L, window=SURFACE_WINDOW) -> np.ndarray:
    """Per grain, the highest top ``y + r`` of a mobile grain within ``window`` of it along
    x (periodic; cells of 1/8 <d>, so the window is exact to 1/8 <d>)."""
    x = np.asarray(x, float); top = np.asarray(y, float) + np.asarray(radius, float)
    mob = ~np.asarray(fixed).astype(bool)
    nc = max(1, int(np.ceil(L * 8.0)))
    cell = np.floor(np.mod(x, L) / (L / nc)).astype(np.int64) % nc
    cmax = np.full(nc, -np.inf)
    np.maximum.at(cmax, cell[mob], top[mob])
    k = int(np.ceil(window / (L / nc)))
    wmax = cmax.copy()
    for s in range(1, min(k, nc) + 1):
        wmax = np.maximum(wmax, np.maximum(np.roll(cmax, s), np.roll(cmax, -s)))
    return wmax[cell]


def load_depths(ds) -> np.ndarray:
    """Depth (<d>) of every grain's top below the local surface (:func:`local_surface`)."""
    x = ds["x"].values; y = ds["y"].values; r = ds["radius"].values
    return local_surface(x, y, r, ds["fixed"].values, float(ds.attrs["L"])) - (y + r)


def choose_load_grains(ds, n_loads=DEFAULT_N_LOADS, seed=0, *, depth_min=LOAD_DEPTH_MIN,
                       depth_max=LOAD_DEPTH_MAX, surface_tol=None,
                       min_contacts=MIN_CONTACTS) -> np.ndarray:
    """Indices of the load grains of a Layer dataset (module docstring), in bin order.

    ``depth_min``, ``depth_max`` (<d>): band of the grain's top below the local surface;
    ``surface_tol`` (<d>, default None): if given, the former rule instead (top within
    ``surface_tol`` of the bin's highest top; the depth band is then not used).
    """
    if int(n_loads) < 1:
        raise ValueError(f"n_loads must be >= 1, got {n_loads}")
    if surface_tol is None and not (0 <= depth_min <= depth_max):
        raise ValueError(f"need 0 <= depth_min <= depth_max, got {depth_min}, {depth_max}")
    x = ds["x"].values; y = ds["y"].values; r = ds["radius"].values
    fixed = ds["fixed"].values.astype(bool)
    ci = ds["contact_i"].values; cj = ds["contact_j"].values
    L = float(ds.attrs["L"])
    ok = load_path_grains(fixed, ci, cj) & (contact_counts(x.size, ci, cj) >= min_contacts)
    if surface_tol is None:
        dep = load_depths(ds)
        ok &= (dep >= depth_min) & (dep <= depth_max)
    rng = np.random.default_rng(int(seed))
    width = L / int(n_loads)
    offset = rng.uniform(0.0, width)
    b = np.floor(np.mod(x - offset, L) / width).astype(np.int64) % int(n_loads)
    top = y + r
    out = []
    for k in range(int(n_loads)):
        cand = np.flatnonzero(ok & (b == k))
        if cand.size == 0:
            continue
        if surface_tol is not None:
            cand = cand[top[cand] >= top[cand].max() - surface_tol]
        out.append(int(rng.choice(np.sort(cand))))
    return np.array(out, dtype=np.int64)
