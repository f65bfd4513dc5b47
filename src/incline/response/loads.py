"""Load points: grains of the top layer, spread along the slope, chosen from the seed.

Choice (reproducible: the same layer and seed give the same grains):

1. Eligible grains are mobile grains with at least ``min_contacts`` (default 2) contacts
   that belong to a cluster of the contact network touching the substrate
   (:func:`load_path_grains`): a force on any other grain has no path to the substrate.
2. The period ``[0, L)`` is cut into ``n_loads`` equal bins, shifted by a random offset
   drawn from ``seed``; so the loads are spread along the slope at least about
   ``L / n_loads`` apart on average, and every bin holds at most one load.
3. In each bin, the candidates are the eligible grains whose top ``y + r`` lies within
   ``surface_tol`` (default 0.5 <d>) of the highest top in the bin: grains of the top layer
   of grains. One of them is drawn at random (seeded). A bin without candidates gives no load.

The paper averages 120-150 loads over about 10 layers: 12 per layer by default.
"""
from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

DEFAULT_N_LOADS = 12
SURFACE_TOL = 0.5      # <d>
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


def choose_load_grains(ds, n_loads=DEFAULT_N_LOADS, seed=0, *, surface_tol=SURFACE_TOL,
                       min_contacts=MIN_CONTACTS) -> np.ndarray:
    """Indices of the load grains of a Layer dataset (module docstring), in bin order."""
    if int(n_loads) < 1:
        raise ValueError(f"n_loads must be >= 1, got {n_loads}")
    x = ds["x"].values; y = ds["y"].values; r = ds["radius"].values
    fixed = ds["fixed"].values.astype(bool)
    ci = ds["contact_i"].values; cj = ds["contact_j"].values
    L = float(ds.attrs["L"])
    ok = load_path_grains(fixed, ci, cj) & (contact_counts(x.size, ci, cj) >= min_contacts)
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
        cand = cand[top[cand] >= top[cand].max() - surface_tol]
        out.append(int(rng.choice(np.sort(cand))))
    return np.array(out, dtype=np.int64)
