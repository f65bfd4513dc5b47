"""A packing held as plain arrays outside any Simulation: grains are added to it one by one,
simulations of the whole of it or of a sub-region are cut from it, and what they moved is
written back (the grain-by-grain deposition's local relaxation).

Simulation frame and reduced units of docs/conventions.md (x periodic with period L, y up,
lengths in <d>, masses in <m>). A sub-region is a set of grains (global indices, sorted),
some of them held fixed for the time of its simulation; grains outside it are left out, so
its simulation must end before a moving grain can reach one of them (the caller's test).
The tangential springs are kept as sorted arrays (i < j, global indices): a sub-region's
simulation starts with the springs between its grains; writing it back replaces every
spring touching a grain it moved.
"""
from __future__ import annotations

import numpy as np

from .engine import Simulation
from .params import ContactModel

HEADROOM = 100.0  # <d>: a sub-region's box top above its highest grain


class Deposit:
    """Grains of a packing (substrate included) and their springs.

    ``x, y, radius, mass, fixed``: the initial grains (usually the fixed substrate);
    ``capacity``: how many grains will be added (the arrays grow if more are); ``y_lo``:
    the lowest height a grain of any simulation cut from it may reach.
    """

    # checkpoint names of the per-grain arrays (those of ``arrays()``)
    _NAMES = {"x": "x", "y": "y", "r": "radius", "m": "mass", "vx": "vx", "vy": "vy",
              "w": "w", "img": "img", "fixed": "fixed"}

    def __init__(self, x, y, radius, mass, fixed, L: float, capacity: int = 0,
                 y_lo: float = -5.0):
        n0 = len(x)
        self.L = float(L)
        self.y_lo = float(y_lo)
        self.n = 0
        self._allocate(n0 + capacity)
        self.x[:n0], self.y[:n0], self.radius[:n0], self.mass[:n0] = x, y, radius, mass
        self.fixed[:n0] = fixed
        self.n = n0
        self.spring_i = np.zeros(0, np.int64)
        self.spring_j = np.zeros(0, np.int64)
        self.spring_xi = np.zeros(0)
        self.spring_xr = np.zeros(0)   # rolling displacements (zero without rolling resistance)

    def _allocate(self, cap):
        old = {a: getattr(self, a)[:self.n] for a in self._NAMES.values()} if self.n else {}
        for a in self._NAMES.values():
            dtype = np.int64 if a == "img" else np.uint8 if a == "fixed" else np.float64
            arr = np.zeros(cap, dtype)
            if a in old:
                arr[:self.n] = old[a]
            setattr(self, a, arr)

    def add(self, x: float, y: float, radius: float, mass: float) -> int:
        """Add one mobile grain at rest at (x, y); returns its index."""
        k = self.n
        if k == len(self.x):
            self._allocate(2 * k + 1)
        self.x[k], self.y[k], self.radius[k], self.mass[k] = x, y, radius, mass
        self.vx[k] = self.vy[k] = self.w[k] = 0.0
        self.img[k] = 0
        self.n += 1
        return k

    def region(self, g: int, radius: float, shell: float):
        """The sub-region around grain g: (idx, hold), idx the sorted indices of the grains
        whose centres lie within radius + shell of g's (nearest periodic image), hold True
        for those at radius or beyond (held fixed while the region is simulated)."""
        n = self.n
        dx = self.x[:n] - self.x[g]
        dx -= self.L * np.rint(dx / self.L)
        dist = np.hypot(dx, self.y[:n] - self.y[g])
        idx = np.flatnonzero(dist < radius + shell)
        return idx, dist[idx] >= radius

    def simulation(self, model: ContactModel, alpha: float, idx=None, hold=None) -> Simulation:
        """A Simulation of grains ``idx`` (sorted global indices; default all), those where
        ``hold`` is True fixed, with the springs between them. Its grain k is grain idx[k]
        here; its box is [y_lo, highest grain + HEADROOM]."""
        if idx is None:
            idx = np.arange(self.n)
        fixed = self.fixed[idx].copy()
        if hold is not None:
            fixed[hold] = 1
        sim = Simulation(self.x[idx], self.y[idx], self.radius[idx], self.mass[idx], fixed,
                         self.L, model, alpha, self.vx[idx], self.vy[idx], self.w[idx],
                         y_lo=self.y_lo, y_hi=float(np.max(self.y[idx])) + HEADROOM)
        sim.img[:] = self.img[idx]
        inside = np.zeros(self.n, bool)
        inside[idx] = True
        loc = -np.ones(self.n, np.int64)
        loc[idx] = np.arange(len(idx))
        take = inside[self.spring_i] & inside[self.spring_j]
        sim.set_springs(loc[self.spring_i[take]], loc[self.spring_j[take]], self.spring_xi[take],
                        self.spring_xr[take])
        return sim

    def write_back(self, sim: Simulation, idx=None):
        """Copy the state of the grains ``sim`` moved (its mobile ones; ``sim`` cut by
        :meth:`simulation` with the same ``idx``) and every spring touching them back here."""
        if idx is None:
            idx = np.arange(self.n)
        movable = sim.fixed == 0
        mv = idx[movable]
        self.x[mv] = sim.x[movable]; self.y[mv] = sim.y[movable]
        self.vx[mv] = sim.vx[movable]; self.vy[mv] = sim.vy[movable]; self.w[mv] = sim.w[movable]
        self.img[mv] = sim.img[movable]
        moved = np.zeros(self.n, bool)
        moved[mv] = True
        keep = ~(moved[self.spring_i] | moved[self.spring_j])
        si, sj, sx = sim.springs()
        sr = sim.rolling_springs()
        take = movable[si] | movable[sj]
        self._set_springs(np.r_[self.spring_i[keep], idx[si[take]]],
                          np.r_[self.spring_j[keep], idx[sj[take]]],
                          np.r_[self.spring_xi[keep], sx[take]],
                          np.r_[self.spring_xr[keep], sr[take]])

    def _set_springs(self, i, j, xi, xr=None):
        i = np.asarray(i, np.int64)
        j = np.asarray(j, np.int64)
        # sorted by (i, j), stable: the permutation of np.lexsort((j, i)) (one integer key
        # i * M + j, M > every j; over 15x faster: write_back's two runs are each sorted)
        m = int(j.max()) + 1 if j.size else 1
        order = np.argsort(i * m + j, kind="stable")
        self.spring_i = i[order]
        self.spring_j = j[order]
        self.spring_xi = np.asarray(xi, np.float64)[order]
        self.spring_xr = (np.zeros(order.size) if xr is None
                          else np.asarray(xr, np.float64)[order])

    def arrays(self) -> dict:
        """Everything needed to restore the deposit (a checkpoint): per-grain arrays and
        the springs (``spring_i``, ``spring_j``, ``spring_xi``; ``spring_xr`` only when a
        rolling displacement is non-zero)."""
        out = {k: getattr(self, a)[:self.n].copy() for k, a in self._NAMES.items()}
        out.update(spring_i=self.spring_i.copy(), spring_j=self.spring_j.copy(),
                   spring_xi=self.spring_xi.copy())
        if np.any(self.spring_xr != 0.0):
            out["spring_xr"] = self.spring_xr.copy()
        return out

    def restore(self, arr: dict):
        """Set the deposit to the state ``arrays()`` returned."""
        n = len(arr["x"])
        if n > len(self.x):
            self._allocate(n)
        for k, a in self._NAMES.items():
            getattr(self, a)[:n] = arr[k]
        self.n = n
        self._set_springs(arr["spring_i"], arr["spring_j"], arr["spring_xi"], arr.get("spring_xr"))
