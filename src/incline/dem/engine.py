"""The DEM simulation object: state, neighbour lists, runs, static equilibrium.

Simulation frame (docs/conventions.md): x along the substrate, downhill, periodic with period
L; y normal to it, up; gravity g (sin alpha, -cos alpha) with g = 1. Reduced units.

Reaching static equilibrium fast (``run_to_static(gamma=...)``): a global viscous damping
force -gamma m v and torque -gamma I w act on every mobile grain while it is on. It is a
relaxation device only: it is switched on by the protocols for the final relaxation (and
between GG drops), never while a protocol's dynamics matter (rain, flow). Its default
rate ``GAMMA_RELAX`` (1/time) damps the layer's slow collective "breathing" mode, which
contact damping alone is slow to kill (measured in docs/dem.md: benchmarks/relaxation.py).

Editing a Simulation from outside goes through its public operations (docs/dem.md):
``set_alpha``, ``set_external_force``, ``springs`` / ``set_springs`` (restoring tangential
springs, and with rolling resistance the rolling displacements: ``rolling_springs``), ``with_grains`` / ``subset`` (adding, removing grains), ``refresh`` (after
positions were edited in place); sub-regions of a packing: ``incline.dem.deposit``.

Static criterion (:class:`StaticCriterion`): checked every ``check_every`` steps; the
layer is static when, for every mobile grain, |unbalanced force| < force_tol m g,
|unbalanced torque| < force_tol m g R, and the kinetic energy per mobile grain is
< ke_tol <m> g <d>, at every check during ``hold_time``.
"""
from __future__ import annotations

import contextlib
import dataclasses
import logging
import math
import time as _time

import numba
import numpy as np

from .. import config as C
from . import _kernels as K
from ._kernels import ERR_BOX, ERR_NAN, ERR_OVERLAP  # noqa: F401  (SimulationError.code values)
from .params import ContactModel

log = logging.getLogger("incline.dem")

SERIAL_BELOW = 2000  # grains: smaller systems run on one thread (parallel start-up dominates)
GAMMA_RELAX = 2.0   # 1 / sqrt(<d>/g), global damping rate used for relaxation
DEFAULT_SKIN = 0.25  # <d>
SKIN_MAX = 1.0       # <d>, the widest skin fast flows get (see Simulation._adapt_skin)
REBUILD_MIN_STEPS = 25


class SimulationError(RuntimeError):
    """A loud failure of the integration; ``code`` says which: ``ERR_NAN`` (a non-finite
    position or spin), ``ERR_OVERLAP`` (an overlap beyond ``max_overlap_frac`` of the
    smaller radius), ``ERR_BOX`` (a grain outside [y_lo, y_hi])."""

    def __init__(self, message, code=None):
        super().__init__(message)
        self.code = code


@dataclasses.dataclass(frozen=True)
class StaticCriterion:
    force_tol: float = C.STATIC_FORCE_TOL
    ke_tol: float = C.STATIC_KE_TOL
    hold_time: float = C.STATIC_HOLD_TIME
    check_every: int = 50

    def __post_init__(self):
        for name in ("force_tol", "ke_tol", "hold_time"):
            v = getattr(self, name)
            if not (v > 0 and math.isfinite(v)):
                raise ValueError(f"static criterion: {name} = {v} must be > 0")
        if self.check_every < 1:
            raise ValueError("static criterion: check_every must be >= 1")

    def hold_checks(self, dt: float) -> int:
        return max(1, int(math.ceil(self.hold_time / (self.check_every * dt))))


class Simulation:
    """A periodic-in-x packing of discs over fixed substrate grains.

    Positions in the simulation frame, lengths in <d>, masses in <m>, velocities in
    sqrt(g <d>), spins in sqrt(g/<d>); ``alpha`` in degrees; ``fixed`` 1 for grains that
    never move. ``y_lo``, ``y_hi``: the box a grain must stay in (default 5 <d> below the
    lowest grain, 100 <d> above the highest).
    """

    def __init__(self, x, y, radius, mass, fixed, L, model: ContactModel, alpha: float,
                 vx=None, vy=None, w=None, skin: float = DEFAULT_SKIN,
                 y_lo: float | None = None, y_hi: float | None = None,
                 max_overlap_frac: float = C.MAX_OVERLAP_FRACTION):
        n = len(x)
        self.n = n
        self.L = float(L)
        self.model = model
        f64 = lambda a: np.ascontiguousarray(a, dtype=np.float64).copy()
        self.x = np.mod(f64(x), self.L)
        self.y = f64(y)
        self.radius = f64(radius)
        self.mass = f64(mass)
        self.fixed = np.ascontiguousarray(fixed, dtype=np.uint8).copy()
        self.inertia = 0.5 * self.mass * self.radius ** 2
        z = np.zeros(n)
        self.vx = f64(vx) if vx is not None else z.copy()
        self.vy = f64(vy) if vy is not None else z.copy()
        self.w = f64(w) if w is not None else z.copy()
        self.vx[self.fixed == 1] = 0.0
        self.vy[self.fixed == 1] = 0.0
        self.w[self.fixed == 1] = 0.0
        self.img = np.zeros(n, np.int64)
        self.extfx = z.copy()
        self.extfy = z.copy()
        self.fx = z.copy()
        self.fy = z.copy()
        self.tq = z.copy()
        self.skin = float(skin)
        self.max_overlap_frac = float(max_overlap_frac)
        self.serial_below = SERIAL_BELOW
        self.y_lo = float(np.min(self.y) - 5.0) if y_lo is None else float(y_lo)
        self.y_hi = float(np.max(self.y) + 100.0) if y_hi is None else float(y_hi)
        self.time = 0.0
        self.step = 0
        self.alpha = float(alpha)
        self.dt = model.dt
        self._check_inputs()
        self.pi = np.zeros(0, np.int64)
        self.pj = np.zeros(0, np.int64)
        self.xi = np.zeros(0)
        self.xr = np.zeros(0)
        self._rebuild()
        self._compute_forces(update_history=False)

    # ------------------------------------------------------------------ checks
    def _check_inputs(self):
        if self.L <= 0:
            raise ValueError(f"period L = {self.L} must be > 0")
        for name in ("x", "y", "radius", "mass"):
            a = getattr(self, name)
            if a.shape != (self.n,) or not np.all(np.isfinite(a)):
                raise ValueError(f"{name} must be {self.n} finite values")
        if np.any(self.radius <= 0) or np.any(self.mass <= 0):
            raise ValueError("radius and mass must be > 0 for every grain")
        if 2 * (2 * self.radius.max() + self.skin) > self.L:
            raise ValueError(f"period L = {self.L} must exceed twice the neighbour cut-off")
        mob = self.fixed == 0
        if mob.any():
            m_eff_min = 0.5 * self.mass[mob].min()
            omega = math.sqrt(max(self.model.kn, 3.0 * self.model.kt) / m_eff_min)
            if self.dt * omega > 0.5:
                raise ValueError(
                    f"time step dt = {self.dt:.3g} too large for the stiffness: dt * omega_max = "
                    f"{self.dt * omega:.3g} must be < 0.5 (lighter grains or stiffer springs "
                    "need a smaller dt_over_tc)")

    @property
    def gravity(self):
        a = math.radians(self.alpha)
        return math.sin(a), -math.cos(a)

    def set_alpha(self, alpha: float):
        """Tilt the substrate to alpha (degrees): only gravity's direction changes."""
        self.alpha = float(alpha)
        self._compute_forces(update_history=False)

    def set_external_force(self, fx, fy):
        """External force on each grain (simulation frame, units of <m> g), added to
        gravity and the contacts from now on."""
        self.extfx = np.ascontiguousarray(fx, dtype=np.float64).copy()
        self.extfy = np.ascontiguousarray(fy, dtype=np.float64).copy()
        self._compute_forces(update_history=False)

    # ------------------------------------------------------------------ springs
    @property
    def rolling(self) -> bool:
        """True when the contact law has rolling resistance (mu_r > 0)."""
        return self.model.rolling_friction > 0.0

    def _spring_pairs(self):
        keep = self.xi != 0.0
        if self.rolling:
            keep |= self.xr != 0.0
        return keep

    def springs(self):
        """The pairs with a spring: (i, j, xi), grain indices i < j, xi the tangential spring
        elongation (length, along the contact's tangent t = (-n_y, n_x)), in pair order;
        the pairs with a non-zero xi (with rolling resistance: or a non-zero rolling
        displacement, see :meth:`rolling_springs`)."""
        keep = self._spring_pairs()
        return self.pi[keep].copy(), self.pj[keep].copy(), self.xi[keep].copy()

    def rolling_springs(self):
        """The rolling displacements (length, along t) of the pairs of :meth:`springs`, in
        the same order (zeros without rolling resistance)."""
        return self.xr[self._spring_pairs()].copy()

    def set_springs(self, i, j, xi, xr=None):
        """Restore tangential springs: pair (i[k], j[k]) (either order) gets elongation
        xi[k] (and rolling displacement xr[k] if given, with rolling resistance); every other
        pair gets none. Pairs beyond the neighbour cut-off (not in contact) are dropped.
        Pair and net forces are then recomputed without advancing the springs (the state's
        forces at the present positions and velocities)."""
        i = np.asarray(i, np.int64)
        j = np.asarray(j, np.int64)
        lo, hi = np.minimum(i, j), np.maximum(i, j)
        order = np.lexsort((hi, lo))
        self.xi = K.carry_history(lo[order], hi[order],
                                  np.asarray(xi, np.float64)[order], self.pi, self.pj)
        if self.rolling and xr is not None:
            self.xr = K.carry_history(lo[order], hi[order],
                                      np.asarray(xr, np.float64)[order], self.pi, self.pj)
        else:
            self.xr = np.zeros(self.pi.shape[0])
        self._compute_forces(update_history=False)

    def refresh(self):
        """After positions were edited in place: rebuild the neighbour lists (springs of
        pairs still within reach kept) and recompute the forces without advancing springs."""
        self._rebuild()
        self._compute_forces(update_history=False)

    # ------------------------------------------------------------------ lists
    def _adapt_skin(self, steps_since_build: int):
        """Widen the Verlet skin when lists expire within REBUILD_MIN_STEPS (fast flows), up
        to SKIN_MAX and to what the period allows. The pair list never changes the physics
        (every pair within reach is in it), so neither does the skin."""
        if steps_since_build < REBUILD_MIN_STEPS:
            cap = min(SKIN_MAX, 0.5 * self.L / 2.0 - 2.0 * float(self.radius.max()) - 1e-9)
            self.skin = max(self.skin, min(1.5 * self.skin, cap))

    def _rebuild(self):
        self._built_at = self.step
        ni, nj = K.build_pairs(self.x, self.y, self.radius, self.fixed, self.L, self.skin)
        self.xi = K.carry_history(self.pi, self.pj, self.xi, ni, nj)
        if self.rolling:
            self.xr = K.carry_history(self.pi, self.pj, self.xr, ni, nj)
        else:
            self.xr = np.zeros(ni.shape[0])
        self.pi, self.pj = ni, nj
        self.ptr, self.pair, self.sign = K.build_csr(self.n, ni, nj)
        self.eta = K.pair_eta(ni, nj, self.mass, self.fixed, 2.0 * self.model.zeta * math.sqrt(self.model.kn))
        m = ni.shape[0]
        self.pfx = np.zeros(m)
        self.pfy = np.zeros(m)
        self.pft = np.zeros(m)
        self.pfn = np.zeros(m)
        self.pmr = np.zeros(m)
        self.xb = self.x.copy()
        self.yb = self.y.copy()
        self.n_rebuilds = getattr(self, "n_rebuilds", -1) + 1

    def _rolling_args(self):
        """(xr, pmr, kr, mu_r) for the kernels: xr = pmr = None without rolling resistance
        (the kernels' rolling code is then compiled out, _kernels docstring)."""
        m = self.model
        if self.rolling:
            return self.xr, self.pmr, m.kr, m.rolling_friction
        return None, None, m.kr, m.rolling_friction

    def _compute_forces(self, update_history: bool):
        with self._threads():
            self._compute_forces_now(update_history)

    def _compute_forces_now(self, update_history: bool):
        bad = -np.ones(1, np.int64)
        m = self.model
        K.pair_forces(self.x, self.y, self.vx, self.vy, self.w, self.radius, self.pi, self.pj,
                      self.xi, self.eta, self.pfx, self.pfy, self.pft, self.pfn,
                      m.kn, m.kt, m.mu, self.dt, self.L, update_history, self.max_overlap_frac, bad,
                      *self._rolling_args())
        gx, gy = self.gravity
        K.accumulate(self.radius, self.mass, self.ptr, self.pair, self.sign, self.pfx, self.pfy,
                     self.pft, gx, gy, self.extfx, self.extfy, self.fx, self.fy, self.tq,
                     self._rolling_args()[1], m.rolling_friction)
        if bad[0] >= 0:
            self._raise(K.ERR_OVERLAP, bad[0])

    # ------------------------------------------------------------------ running
    def _raise(self, code, who):
        if code == K.ERR_OVERLAP:
            i, j = int(self.pi[who]), int(self.pj[who])
            raise SimulationError(
                f"step {self.step}: overlap of grains {i} and {j} exceeds "
                f"{self.max_overlap_frac} of the smaller radius (time step too large, "
                "or grains inserted overlapping)", code)
        if code == K.ERR_NAN:
            raise SimulationError(f"step {self.step}: grain {int(who)} has a non-finite position or spin", code)
        if code == K.ERR_BOX:
            raise SimulationError(
                f"step {self.step}: grain {int(who)} left the box (y = {self.y[who]:.4g} outside "
                f"[{self.y_lo:.4g}, {self.y_hi:.4g}])", code)
        raise SimulationError(f"step {self.step}: error code {code}", code)

    def run(self, nsteps: int, gamma: float = 0.0, criterion: StaticCriterion | None = None,
            _held: int = 0):
        """Advance up to nsteps steps; returns (status, consecutive static checks).

        status is "done" or, with a criterion, "static" as soon as it holds. Systems of
        fewer than SERIAL_BELOW grains run on one thread (results do not depend on the
        number of threads: every force sum has a fixed order).
        """
        with self._threads() as nt:
            return self._run(nsteps, gamma, criterion, _held, nt == 1)

    @contextlib.contextmanager
    def _threads(self):
        """One thread for small systems (see SERIAL_BELOW), all threads otherwise; yields
        the number of threads the kernels run on."""
        nt = numba.get_num_threads()
        if self.n < self.serial_below and nt > 1:
            numba.set_num_threads(1)
            try:
                yield 1
            finally:
                numba.set_num_threads(nt)
        else:
            yield nt

    def _run(self, nsteps, gamma, criterion, _held, serial):
        m = self.model
        gx, gy = self.gravity
        out = np.zeros(4)
        done = 0
        midstep = False
        held = _held
        crit = criterion
        hold_checks = crit.hold_checks(self.dt) if crit else 0
        check_every = crit.check_every if crit else 1
        ftol = crit.force_tol if crit else 0.0
        ketol = crit.ke_tol if crit else 0.0
        self.last_measures = (math.nan, math.nan, math.nan)
        while done < nsteps:
            status, k, held = K.run_kernel(
                nsteps - done, self.x, self.y, self.vx, self.vy, self.w, self.fx, self.fy, self.tq,
                self.img, self.radius, self.mass, self.inertia, self.fixed, self.extfx, self.extfy,
                self.xb, self.yb, self.pi, self.pj, self.xi, self.eta, self.ptr, self.pair, self.sign,
                self.pfx, self.pfy, self.pft, self.pfn, m.kn, m.kt, m.mu, self.dt, self.L, gx, gy,
                float(gamma), self.skin, self.y_lo, self.y_hi, self.max_overlap_frac,
                check_every, ftol, ketol, hold_checks, held, midstep, self.step,
                serial, out, *self._rolling_args())
            done += k
            self.step += k
            self.time = self.step * self.dt
            if crit:
                self.last_measures = (out[0], out[1], out[2])
            if status == K.RUN_REBUILD:
                self._adapt_skin(self.step - self._built_at)
                self._rebuild()
                midstep = True
                continue
            midstep = False
            if status < 0:
                self._raise(status, int(out[3]))
            if status == K.RUN_STATIC:
                return "static", held
        return "done", held

    def run_to_static(self, max_time: float, gamma: float = GAMMA_RELAX,
                      criterion: StaticCriterion | None = None, chunk: int = 5000,
                      log_every: float = 5.0, on_chunk=None, label: str = "relax"):
        """Run until the static criterion holds ("static") or for max_time ("flowing").

        Logs progress (step, simulated time, kinetic energy per grain, largest unbalanced
        force) every ``log_every`` wall seconds; ``on_chunk(sim)`` is called between
        chunks (checkpoints).
        """
        crit = criterion or StaticCriterion()
        t_end = self.time + max_time
        held = 0
        last = _time.monotonic()
        while self.time < t_end - 0.5 * self.dt:
            nst = min(chunk, int(round((t_end - self.time) / self.dt)))
            if nst <= 0:
                break
            status, held = self.run(nst, gamma=gamma, criterion=crit, _held=held)
            if status == "static":
                return "static"
            now = _time.monotonic()
            if now - last > log_every:
                fm, tm, ke = self.last_measures
                log.info("%s: step %d  t %.1f  KE/grain %.3g  max|F|/mg %.3g  max|T|/mgR %.3g",
                         label, self.step, self.time, ke, fm, tm)
                last = now
            if on_chunk is not None:
                on_chunk(self)
        return "flowing"

    # ------------------------------------------------------------------ measures
    def kinetic_energy(self) -> float:
        mob = self.fixed == 0
        return float(0.5 * np.sum(self.mass[mob] * (self.vx[mob] ** 2 + self.vy[mob] ** 2))
                     + 0.5 * np.sum(self.inertia[mob] * self.w[mob] ** 2))

    def contacts(self):
        """Contacts now in geometric overlap: dict of arrays i, j, nx, ny, fn, ft, xi, delta;
        with rolling resistance also mr (rolling moment, torque on j, <m> g <d>) and xr
        (rolling displacement, length).

        fn and ft (and mr) are those of the last force evaluation (the state's own forces).
        """
        dx = self.x[self.pj] - self.x[self.pi]
        dx -= self.L * np.rint(dx / self.L)
        dy = self.y[self.pj] - self.y[self.pi]
        r = np.hypot(dx, dy)
        rs = self.radius[self.pi] + self.radius[self.pj]
        on = r < rs
        c = dict(i=self.pi[on].copy(), j=self.pj[on].copy(), nx=dx[on] / r[on], ny=dy[on] / r[on],
                 fn=self.pfn[on].copy(), ft=self.pft[on].copy(), xi=self.xi[on].copy(),
                 delta=(rs - r)[on])
        if self.rolling:
            c.update(mr=self.pmr[on].copy(), xr=self.xr[on].copy())
        return c

    def unwrapped_x(self):
        return self.x + self.img * self.L

    def pair_force_check(self):
        """Net force and torque on each grain from the stored pair forces (no gravity)."""
        c = self.contacts()
        fx = np.zeros(self.n); fy = np.zeros(self.n); tq = np.zeros(self.n)
        Fx = c["fn"] * c["nx"] - c["ft"] * c["ny"]
        Fy = c["fn"] * c["ny"] + c["ft"] * c["nx"]
        np.add.at(fx, c["j"], Fx); np.add.at(fy, c["j"], Fy)
        np.add.at(fx, c["i"], -Fx); np.add.at(fy, c["i"], -Fy)
        np.add.at(tq, c["j"], -self.radius[c["j"]] * c["ft"])
        np.add.at(tq, c["i"], -self.radius[c["i"]] * c["ft"])
        if self.rolling:
            np.add.at(tq, c["j"], c["mr"])
            np.add.at(tq, c["i"], -c["mr"])
        return fx, fy, tq

    def with_grains(self, x, y, radius, mass, fixed=None):
        """A new Simulation with grains appended (adding grains): the present grains keep
        their indices, state and springs, the new ones (positions in the simulation frame,
        lengths in <d>, masses in <m>; ``fixed`` 0 or 1, default 0) start at rest. Time and
        step carry over; external forces do not."""
        x, y, radius, mass = (np.atleast_1d(np.asarray(a, np.float64)) for a in (x, y, radius, mass))
        k = len(x)
        fixed = np.zeros(k) if fixed is None else np.broadcast_to(fixed, (k,))
        z = np.zeros(k)
        s = Simulation(np.r_[self.x, x], np.r_[self.y, y], np.r_[self.radius, radius],
                       np.r_[self.mass, mass], np.r_[self.fixed, fixed], self.L, self.model,
                       self.alpha, np.r_[self.vx, z], np.r_[self.vy, z], np.r_[self.w, z],
                       self.skin, self.y_lo, self.y_hi, self.max_overlap_frac)
        s.img[:self.n] = self.img
        s.time, s.step = self.time, self.step
        s.set_springs(*self.springs(), self.rolling_springs())
        return s

    def subset(self, keep):
        """A new Simulation of the grains where ``keep`` is True (removing grains): the kept
        grains are renumbered in order and keep their state and the springs between them.
        Time and step carry over; external forces do not."""
        keep = np.asarray(keep, bool)
        idx = -np.ones(self.n, np.int64)
        idx[keep] = np.arange(keep.sum())
        s = Simulation(self.x[keep], self.y[keep], self.radius[keep], self.mass[keep],
                       self.fixed[keep], self.L, self.model, self.alpha, self.vx[keep],
                       self.vy[keep], self.w[keep], self.skin, self.y_lo, self.y_hi,
                       self.max_overlap_frac)
        pk = keep[self.pi] & keep[self.pj]
        s.img = self.img[keep].copy()
        s.time, s.step = self.time, self.step
        s.set_springs(idx[self.pi[pk]], idx[self.pj[pk]], self.xi[pk], self.xr[pk])
        return s
