"""The contact network of one layer as flat arrays, and the per-grain and per-contact
quantities the microscopic analysis is made of (vectorised numpy, no Python loop over
grains or contacts).

Frames and signs as in docs/conventions.md: the force of grain ``i`` on grain ``j`` is
``fn * n_hat + ft * t_hat`` with ``n_hat = (nx, ny)`` from ``i`` to ``j`` and
``t_hat = (-ny, nx)``; gravity is ``(sin alpha, -cos alpha)`` with ``g = 1``; depth is
``n = y_surface - y``.

Which contacts count. A listed pair counts as a contact only if it carries a repulsive
normal force, ``fn > 0`` (a pair listed with ``fn <= 0`` carries no load and is ignored
everywhere). Contacts between two fixed substrate grains are not part of the network (the
substrate is rigid: such a pair has no equilibrium equation). "Network contacts" are those
with at least one mobile grain; contacts with the substrate are network contacts.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr

from .. import contact_law
from ..layer import surface_and_base
from . import defaults


@dataclass(frozen=True)
class Network:
    """Arrays of one layer, checked. Lengths in <d>, forces in <m> g, alpha in degrees."""
    x: np.ndarray
    y: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    fixed: np.ndarray          # bool
    ci: np.ndarray             # network contacts only (see module docstring)
    cj: np.ndarray
    nx: np.ndarray
    ny: np.ndarray
    fn: np.ndarray
    ft: np.ndarray
    index: np.ndarray          # position of each network contact in the layer's contact list
    L: float
    alpha: float
    mu: float
    y_surface: float
    h: float
    mr: np.ndarray | None = None   # rolling moments (rolling resistance only), <m> g <d>
    mu_r: float = 0.0              # rolling friction (0: none)

    @property
    def rolling(self) -> bool:
        """True when the layer's contact law has rolling resistance."""
        return self.mu_r > 0

    @property
    def n_grains(self) -> int:
        return self.x.size

    @property
    def mobile(self) -> np.ndarray:
        return ~self.fixed

    def depth(self, y):
        """Depth n = y_surface - y (units of <d>)."""
        return self.y_surface - np.asarray(y)

    @property
    def y_base(self) -> float:
        return self.y_surface - self.h


def network_from_layer(ds: xr.Dataset) -> Network:
    """Extract and check the arrays of a Layer dataset (see :mod:`incline.layer`).

    ``y_surface`` and ``h`` are taken from the dataset's attributes (so that the depth of
    a grain is the one the rest of the study uses); ``y_surface`` is measured with
    :func:`incline.layer.surface_and_base` when absent. Raises ValueError on inconsistent
    contacts: indices out of range, a self-contact, a non-unit normal, or a normal that
    disagrees with the nearest-image branch vector by more than
    ``defaults.NORMAL_CHECK_DEG``.
    """
    x = ds["x"].values.astype(float)
    y = ds["y"].values.astype(float)
    r = ds["radius"].values.astype(float)
    m = ds["mass"].values.astype(float)
    fixed = ds["fixed"].values.astype(bool)
    ci = ds["contact_i"].values.astype(np.int64)
    cj = ds["contact_j"].values.astype(np.int64)
    nx = ds["nx"].values.astype(float)
    ny = ds["ny"].values.astype(float)
    fn = ds["fn"].values.astype(float)
    ft = ds["ft"].values.astype(float)
    L = float(ds.attrs["L"])
    if not float(ds.attrs["mu"]) > 0:
        raise ValueError(f"mu = {ds.attrs['mu']}: the friction mobilisation |ft| / (mu fn) "
                         "needs a friction coefficient mu > 0")
    n = x.size
    if ci.size and (ci.min() < 0 or cj.min() < 0 or ci.max() >= n or cj.max() >= n):
        raise ValueError("contact indices out of range of the grain list")
    if np.any(ci == cj):
        raise ValueError("a contact joins a grain to itself")
    if not np.allclose(nx * nx + ny * ny, 1.0, atol=1e-6):
        raise ValueError("contact normals (nx, ny) are not unit vectors")
    lx, ly = branch_vectors(x, y, ci, cj, L)
    cos = (lx * nx + ly * ny) / np.maximum(np.hypot(lx, ly), 1e-300)
    if np.any(cos < np.cos(np.radians(defaults.NORMAL_CHECK_DEG))):
        bad = int(np.argmin(cos))
        raise ValueError(f"contact {bad}: normal (nx, ny) disagrees with the branch vector from "
                         f"contact_i to contact_j (nearest periodic image); check the i/j order")
    keep = (fn > 0) & ~(fixed[ci] & fixed[cj])
    if "y_surface" in ds.attrs:
        ys = float(ds.attrs["y_surface"])
    else:
        ys, _ = surface_and_base(x, y, r, fixed, L)
    mu_r = float(ds.attrs.get("rolling_friction", 0.0))
    rolling = dict(mr=ds["mr"].values.astype(float)[keep], mu_r=mu_r) if mu_r > 0 else {}
    return Network(x=x, y=y, radius=r, mass=m, fixed=fixed, ci=ci[keep], cj=cj[keep],
                   nx=nx[keep], ny=ny[keep], fn=fn[keep], ft=ft[keep],
                   index=np.flatnonzero(keep), L=L, alpha=float(ds.attrs["alpha"]),
                   mu=float(ds.attrs["mu"]), y_surface=ys, h=float(ds.attrs["h"]), **rolling)


def branch_vectors(x, y, ci, cj, L):
    """Branch vectors r_j - r_i, nearest periodic image along x (period L)."""
    lx = x[cj] - x[ci]
    lx = lx - L * np.round(lx / L)
    return lx, y[cj] - y[ci]


def contact_points(net: Network):
    """(t, y) of each network contact: the point of the branch segment that divides it in
    the ratio of the radii (the touching point for touching discs); t in [0, L)."""
    lx, ly = branch_vectors(net.x, net.y, net.ci, net.cj, net.L)
    ri, rj = net.radius[net.ci], net.radius[net.cj]
    w = ri / (ri + rj)
    t = np.mod(net.x[net.ci] + w * lx, net.L)
    return t, net.y[net.ci] + w * ly


def coordination(net: Network, keep=None) -> np.ndarray:
    """Number of network contacts of each grain; with ``keep`` (bool per grain), only the
    contacts whose two grains are both kept."""
    use = np.ones(net.ci.size, bool) if keep is None else (keep[net.ci] & keep[net.cj])
    z = np.bincount(net.ci[use], minlength=net.n_grains)
    z += np.bincount(net.cj[use], minlength=net.n_grains)
    return z


def mobilisation(net: Network) -> np.ndarray:
    """|ft| / (mu fn) of each network contact (:func:`incline.contact_law.mobilisation`)."""
    return contact_law.mobilisation(net.fn, net.ft, net.mu)


def rolling_law(net: Network):
    """The :class:`incline.contact_law.Rolling` of the network contacts (rolling resistance)."""
    return contact_law.Rolling(net.mu_r, 1.0, net.radius[net.ci], net.radius[net.cj], net.mr)


def rolling_mobilisation(net: Network) -> np.ndarray:
    """|M| / (mu_r R_eff fn) of each network contact (rolling resistance only)."""
    return rolling_law(net).mobilisation(net.fn)


def load_along_gravity(net: Network) -> np.ndarray:
    """For each grain, the sum over its contacts of the positive part of (contact force on
    it) . g_hat: the load that its neighbours push onto it along gravity, in <m> g."""
    a = np.radians(net.alpha)
    gx, gy = np.sin(a), -np.cos(a)
    tx, ty = -net.ny, net.nx
    fx = net.fn * net.nx + net.ft * tx      # force of i on j
    fy = net.fn * net.ny + net.ft * ty
    along = fx * gx + fy * gy               # on j: +along; on i: -along
    push = np.bincount(net.cj, weights=np.maximum(along, 0.0), minlength=net.n_grains)
    push += np.bincount(net.ci, weights=np.maximum(-along, 0.0), minlength=net.n_grains)
    return push


def own_weight_grains(net: Network, tol: float = defaults.OWN_WEIGHT_TOL) -> np.ndarray:
    """Mobile grains that carry only their own weight (bool per grain).

    Definition: a mobile grain carries only its own weight when none of its contacts
    pushes it along gravity, i.e. when the positive parts of (contact force on it) . g_hat
    add up to at most ``tol`` times its weight m g (:func:`load_along_gravity`). In static
    equilibrium the contact forces on a grain balance its weight, so the support it
    receives against gravity is then its weight and nothing more: it rests on its
    neighbours and no neighbour rests on it. A grain with no contact at all (a rattler) is
    included. Single pass, no iteration: a grain that holds up such a grain transmits that
    grain's weight besides its own, so it is load-bearing and stays.
    """
    return net.mobile & (load_along_gravity(net) <= tol * net.mass)


def disc_area_below(yc, r, level):
    """Area of each disc (centre height yc, radius r) below each height ``level``.

    Broadcasts: ``yc``, ``r`` of shape (N, 1) against ``level`` of shape (K,) gives (N, K).
    Circular segment: r^2 (pi - acos(u) + u sqrt(1 - u^2)) with u = (level - yc) / r clipped
    to [-1, 1].
    """
    u = np.clip((level - yc) / r, -1.0, 1.0)
    return r * r * (np.pi - np.arccos(u) + u * np.sqrt(1.0 - u * u))


def slab_packing_fraction(net: Network, y_edges) -> np.ndarray:
    """Solid area fraction of each slab between consecutive heights ``y_edges`` (ascending),
    over the whole period L, counting every grain (mobile and fixed) exactly."""
    y_edges = np.asarray(y_edges, float)
    below = disc_area_below(net.y[:, None], net.radius[:, None], y_edges[None, :]).sum(axis=0)
    return np.diff(below) / (net.L * np.diff(y_edges))
