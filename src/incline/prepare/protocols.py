"""The three preparation protocols GG, RL, AV on a rough substrate inclined at alpha.

Simulation frame and reduced units of docs/conventions.md. Every protocol ends with the DEM's
static criterion (``incline.dem.engine.StaticCriterion``) or, at its time limit, with
outcome ``flowing``. Common to all:

* Box: period L = sqrt(N a / (phi_guess * aspect)) with a = pi/4 <d^2> the mean grain area,
  aspect = h/L (default 1/6, the paper's) and phi_guess = 0.82 used **only to size the
  box**; h and phi are then measured, not imposed.
* Substrate: a row of fixed, size-distributed discs (``incline.dem.grains.substrate``).
* Final relaxation ("quench"): once the protocol's own dynamics have brought the kinetic
  energy per grain below ``ke_switch`` (default 1e-4 <m> g <d>; at 1e-3 the quench
  shifted the mean friction mobilisation by +0.014, 3 paired sigma, benchmarks/relaxation.py), a global viscous damping
  -gamma m v, -gamma I w (gamma = ``gamma_relax``, default 2 / sqrt(<d>/g)) is switched on
  to kill the slowly decaying collective "breathing" mode; a layer still flowing never
  gets below ke_switch and so is never quenched.
* Release check: a layer that the damped quench brought to the static criterion is released
  (damping off) for ``release_time`` (default 20 time units) of its own dynamics. It is
  ``static`` only if its kinetic energy per grain stays below ke_switch all that time (it is
  then quenched once more to the static criterion, which it nearly meets already); otherwise
  its own dynamics go on (switch, quench, check again). So the outcome never rests on the
  damping: a damped layer above its stopping angle creeps at the terminal velocity
  g (sin alpha - mu_eff cos alpha) / gamma and can jam after a time that depends only on how
  long one waits (measured before this check, AV at N = 300: static at 20-24 deg after up to
  1156 time units of damped creep, so its outcome was set by max_time). The total simulated
  time of a protocol's settling stage is capped by ``max_time``; beyond it the outcome is
  ``flowing``. Default max_time = 1000: in alpha_c scans at N = 300 with limits 400, 1200
  and 2400 (benchmarks/alpha_c_scan.py; docs/prepare.md) no layer stopped later than 597 time
  units (RL at 18 deg, one of 6 seeds flowed that long and stopped), and every layer still
  moving at 1200 or 2400 was a steady flow (KE/grain >= 0.26, 2600 times ke_switch); at 400
  that RL layer was cut short.
* Runaway flows: well above alpha_c a layer accelerates without bound until impacts overlap
  more than the engine allows or a grain is thrown out of the box (measured: RL, N = 300 at
  27-30 deg). If that happens after the protocol's own start (rain, AV flow) while the mobile
  grains' mean downhill velocity exceeds ``RUNAWAY_VX`` (1 sqrt(g <d>)), the outcome is
  ``flowing`` with ``info_runaway_time``; any other integration failure is raised.

RL, rain-like: all N grains start at rest on a regular lattice of pitch ``rl_pitch``
(> the largest diameter: no contacts) above the substrate; gravity acts from t = 0.

AV, avalanched: an RL-like start at the steep angle ``av_flow_alpha`` (default 20 deg:
above alpha_c (17.5 deg for RL at N = 300, lower for thicker layers), and low enough for a
steady flow: at 24 deg layers of 12-23 <d> keep accelerating with this contact model, and at
22 deg a 3600-grain layer's surface grains reach impact speeds that overlap half a radius;
measured); the flow runs until it is steady -
the mean kinetic energy over the last ``av_steady_window`` (20) time units differs by less
than ``av_steady_tol`` (5 %) from the window before - and the grains' mean displacement
along x has reached ``av_flow_lengths`` system lengths (default 3); then
alpha is set abruptly to the target angle and the kinetic energy of the whole system is
reduced by the global viscous damping -gamma m v, -gamma I w (gamma = gamma_relax) applied
to every grain for ``av_quench_time`` (default 10 time units = 20 / gamma). The damping is
then released and the layer evolves under its own dynamics, as an RL layer after its rain;
the quench switch is armed only after ``release_time`` of own dynamics, so that a layer that
the damping merely slowed down has time to show that it accelerates again; then the common
quench and release check; max_time counts from the tilt.

GG, grain by grain: grains are added one after the other, at rest, at a uniformly random
x, placed just above (gap ``gg_gap``) the highest grain or substrate disc under them.
Between drops only the grains near the new one are relaxed (the fast scheme): grains
within ``gg_active_radius`` of the dropped grain move, those in a further shell of
``gg_shell`` are held fixed for the time of the drop, the rest is left out; the region
follows the new grain if it rolls away. The relaxation criterion between drops is the
static criterion with ``gg_force_tol`` (1e-2) held for ``gg_hold_time`` (0.2), under
global damping ``gg_gamma`` (2, about critical for a grain rocking in its pocket: with 5
the drops were overdamped and cost 1.6x the steps). A local region never passes on the
weight it gains to the grains below it, so every ``gg_global_rows`` (0.25) rows of grains
(that many times L / <d> drops) the whole deposit is relaxed once under the same damping
and criterion: without it the deep layers took the whole weight only in the final settle,
and the layers came out with a 12 % weaker four-fold contact anisotropy than the slow
reference (-2.5 standard errors over 14 seeds, docs/prepare.md). After the last drop the
whole layer settles like the others (own dynamics to the switch, quench, release check).
The drops themselves are damped: a dropped grain cannot gather speed rolling down the
slope, which an undamped deposit allows; the release check tests the finished layer, not
the deposition. ``gg_scheme="full"`` relaxes the whole layer after every drop instead
(the slow reference; ``benchmarks/gg_local_vs_full.py`` compares the two).
"""
from __future__ import annotations

import dataclasses
import logging
import math
import time as _time

import numpy as np

from .. import config as C
from ..dem import _kernels as K
from ..dem import grains as G
from ..dem.engine import GAMMA_RELAX, Simulation, SimulationError, StaticCriterion
from ..dem.params import ContactModel

log = logging.getLogger("incline.prepare")

PREPS = ("GG", "RL", "AV")
RUNAWAY_VX = 1.0      # sqrt(g <d>): mean downhill velocity of a runaway flow (module docstring)
MIN_THICKNESS = 4.0   # <d>: thinner layers are refused


@dataclasses.dataclass
class PrepareConfig:
    prep: str = "RL"
    alpha: float = 0.0
    n_grains: int = 3600
    seed: int = 0
    aspect: float = 1.0 / 6.0
    phi_guess: float = 0.82
    size_dist: str = "uniform"
    d_min: float = C.DEFAULT_D_MIN
    d_max: float = C.DEFAULT_D_MAX
    kn: float = C.DEFAULT_KN
    kt_over_kn: float = C.DEFAULT_KT_OVER_KN
    mu: float = C.DEFAULT_MU
    restitution: float = C.DEFAULT_RESTITUTION
    dt_over_tc: float = C.DEFAULT_DT_OVER_TC
    force_tol: float = C.STATIC_FORCE_TOL
    ke_tol: float = C.STATIC_KE_TOL
    hold_time: float = C.STATIC_HOLD_TIME
    gamma_relax: float = GAMMA_RELAX
    ke_switch: float = 1e-4
    max_time: float = 1000.0
    rl_pitch: float = 1.25
    rl_y0: float = 1.5
    av_flow_alpha: float = 20.0
    av_steady_window: float = 20.0
    av_steady_tol: float = 0.05
    av_flow_lengths: float = 3.0
    av_min_flow_time: float = 20.0
    av_max_flow_time: float = 2000.0
    av_quench_time: float = 10.0
    release_time: float = 20.0
    gg_gap: float = 0.01
    gg_active_radius: float = 4.0
    gg_shell: float = 2.5
    gg_force_tol: float = 1e-2
    gg_gamma: float = 2.0
    gg_hold_time: float = 0.2
    gg_max_drop_time: float = 50.0
    gg_scheme: str = "local"
    gg_global_rows: float = 0.25
    gg_checkpoint_every: int = 200

    def validate(self):
        """One clear error naming the field and its allowed range, before any simulation."""
        def bad(field, val, rng):
            raise ValueError(f"prepare: {field} = {val!r} is outside the allowed range {rng}")
        if self.prep not in PREPS:
            bad("prep", self.prep, f"one of {PREPS}")
        if not (0.0 <= self.alpha < 45.0):
            bad("alpha", self.alpha, "[0, 45) degrees")
        if not (isinstance(self.n_grains, (int, np.integer)) and self.n_grains >= 1):
            bad("n_grains", self.n_grains, "integers >= 1")
        if not (0.01 <= self.aspect <= 10):
            bad("aspect", self.aspect, "[0.01, 10] (h/L)")
        if not (0.3 <= self.phi_guess <= 0.9):
            bad("phi_guess", self.phi_guess, "[0.3, 0.9]")
        if not (self.av_flow_alpha > 0 and self.av_flow_alpha < 60):
            bad("av_flow_alpha", self.av_flow_alpha, "(0, 60) degrees")
        if self.gg_scheme not in ("local", "full"):
            bad("gg_scheme", self.gg_scheme, "'local' or 'full'")
        if not (self.gg_global_rows >= 0 and math.isfinite(self.gg_global_rows)):
            bad("gg_global_rows", self.gg_global_rows, ">= 0 (0: no whole-layer relaxation)")
        for f in ("max_time", "gamma_relax", "ke_switch", "rl_pitch", "av_flow_lengths",
                  "gg_gap", "gg_active_radius", "gg_shell", "gg_force_tol", "gg_hold_time",
                  "gg_gamma", "av_steady_window", "av_steady_tol", "av_quench_time",
                  "release_time"):
            v = getattr(self, f)
            if not (v > 0 and math.isfinite(v)):
                bad(f, v, "> 0")
        # the least a layer needs: (AV: damped quench + release before the switch) + check
        need = self.release_time * (2 if self.prep == "AV" else 1) + (
            self.av_quench_time if self.prep == "AV" else 0.0)
        if need >= self.max_time:
            bad("max_time", self.max_time,
                f"> {need:g} (the release check{', the AV quench and release' if self.prep == 'AV' else ''}"
                " must fit in it)")
        if self.rl_pitch <= self.d_max:
            bad("rl_pitch", self.rl_pitch, f"> d_max = {self.d_max} (grains must not touch)")
        G.check_distribution(self.size_dist, self.d_min, self.d_max)
        self.model()  # validates the contact inputs
        StaticCriterion(self.force_tol, self.ke_tol, self.hold_time)
        h_est = self.aspect * self.period()
        if h_est < MIN_THICKNESS:
            raise ValueError(
                f"prepare: n_grains = {self.n_grains} with aspect = {self.aspect:.3g} gives a layer "
                f"about {h_est:.2f} <d> thick; it must be at least {MIN_THICKNESS} <d> "
                f"(n_grains >= {math.ceil(self.min_grains())} at this aspect)")

    def model(self) -> ContactModel:
        return ContactModel(kn=self.kn, kt_over_kn=self.kt_over_kn, mu=self.mu,
                            restitution=self.restitution, dt_over_tc=self.dt_over_tc)

    def grain_area(self) -> float:
        return math.pi / 4.0 * G.second_moment(self.size_dist, self.d_min, self.d_max)

    def period(self) -> float:
        return round(math.sqrt(self.n_grains * self.grain_area() / (self.phi_guess * self.aspect)), 2)

    def min_grains(self) -> float:
        # h_est = aspect * L >= MIN  <=>  N >= MIN^2 phi / (aspect a)
        return MIN_THICKNESS ** 2 * self.phi_guess / (self.aspect * self.grain_area())

    def criterion(self) -> StaticCriterion:
        return StaticCriterion(self.force_tol, self.ke_tol, self.hold_time)


# --------------------------------------------------------------------------- helpers
def _substrate_and_sizes(cfg: PrepareConfig, rng):
    L = cfg.period()
    xs, ys, rs, ms = G.substrate(rng, L, cfg.size_dist, cfg.d_min, cfg.d_max)
    d = G.draw_diameters(rng, cfg.n_grains, cfg.size_dist, cfg.d_min, cfg.d_max)
    return L, (xs, ys, rs, ms), d


def _lattice(n, L, pitch, y0):
    ncol = max(1, int(L / pitch))
    k = np.arange(n)
    return (k % ncol + 0.5) * (L / ncol), y0 + (k // ncol) * pitch


def _natural(sim: Simulation, cfg: PrepareConfig, t_budget: float, label: str,
             t_armed: float = 0.0) -> dict:
    """The protocol's own dynamics (contact damping only) until KE/grain < ke_switch (checked
    only once sim.time >= t_armed) or t_budget. Chunks end on global step multiples, so a
    resumed run matches."""
    chunk = 2000
    last = _time.monotonic()
    nmob = max(1, int(np.sum(sim.fixed == 0)))
    t_end = t_budget
    while sim.time < t_end - 0.5 * sim.dt:
        n = min(chunk - sim.step % chunk, int(round((t_end - sim.time) / sim.dt)))
        sim.run(n)
        ke = sim.kinetic_energy() / nmob
        if _time.monotonic() - last > 5.0:
            log.info("%s: step %d  t %.1f  KE/grain %.3g", label, sim.step, sim.time, ke)
            last = _time.monotonic()
        if ke < cfg.ke_switch and sim.step % chunk == 0 and sim.time >= t_armed:
            break
    return {"t_switch": sim.time}


def _quench(sim: Simulation, cfg: PrepareConfig, t_end: float, label: str):
    """Global damping until static (outcome "static") or simulated time t_end ("flowing")."""
    remaining = t_end - sim.time
    if remaining <= 0.5 * sim.dt:
        return "flowing"
    return sim.run_to_static(remaining, gamma=cfg.gamma_relax, criterion=cfg.criterion(), label=label)


def _holds(sim: Simulation, cfg: PrepareConfig, t_end: float) -> tuple[bool, float, float]:
    """Release check: own dynamics (no global damping) for release_time, in chunks on global
    step multiples; True if the kinetic energy per grain stayed below ke_switch at every
    chunk end. Returns (held, largest KE/grain seen, largest grain displacement in <d>)."""
    mob = sim.fixed == 0
    nmob = max(1, int(mob.sum()))
    x0, y0 = sim.unwrapped_x()[mob], sim.y[mob].copy()
    t_stop = min(t_end, sim.time + cfg.release_time)
    ke_max = 0.0
    while sim.time < t_stop - 0.5 * sim.dt:
        sim.run(min(500 - sim.step % 500, int(round((t_stop - sim.time) / sim.dt))))
        ke_max = max(ke_max, sim.kinetic_energy() / nmob)
        if ke_max >= cfg.ke_switch:
            break
    disp = float(np.max(np.hypot(sim.unwrapped_x()[mob] - x0, sim.y[mob] - y0), initial=0.0))
    return ke_max < cfg.ke_switch and sim.time >= t_stop - 0.5 * sim.dt, ke_max, disp


def _runaway(sim: Simulation, err: SimulationError, info: dict) -> str:
    """Outcome ``flowing`` for a flow that accelerated until the integration failed (overlap
    or a grain out of the box while the mobile grains' mean vx > RUNAWAY_VX); re-raises any
    other failure."""
    mob = sim.fixed == 0
    vx = float(np.mean(sim.vx[mob])) if mob.any() else 0.0
    if err.code not in (K.ERR_OVERLAP, K.ERR_BOX) or not vx > RUNAWAY_VX:
        raise err
    log.warning("runaway flow at t %.1f (mean vx %.2f): %s; outcome flowing", sim.time, vx, err)
    info.update(runaway_time=sim.time, runaway_vx=vx)
    return "flowing"


def _settle(sim: Simulation, cfg: PrepareConfig, t_end: float, label: str, info: dict,
            t_armed: float = 0.0, natural_first: bool = True) -> str:
    """Common end of every protocol: own dynamics until KE/grain < ke_switch (not before
    t_armed), damped quench to the static criterion, release check; repeated until the
    layer holds ("static") or simulated time t_end ("flowing"). Records the number of
    release checks and the last one's figures in info."""
    checks = 0
    while True:
        if natural_first:
            _natural(sim, cfg, t_end, label, t_armed=t_armed)
        natural_first = True
        if sim.time >= t_end - 0.5 * sim.dt or _quench(sim, cfg, t_end, label) == "flowing":
            info["release_checks"] = checks
            return "flowing"
        held, ke_max, disp = _holds(sim, cfg, t_end)
        checks += 1
        info.update(release_checks=checks, release_ke_max=ke_max, release_disp=disp)
        if held:
            return _quench(sim, cfg, t_end, label)
        log.info("%s: t %.1f  released layer moved again (KE/grain %.3g)", label, sim.time, ke_max)


def _mobile_disp(sim, x0):
    return float(np.mean((sim.unwrapped_x() - x0)[sim.fixed == 0]))


# --------------------------------------------------------------------------- protocols
def _rained(cfg: PrepareConfig, rng, alpha):
    """Substrate and grains at rest on the flying lattice (RL start, also AV's)."""
    L, (xs, ys, rs, ms), d = _substrate_and_sizes(cfg, rng)
    x, y = _lattice(cfg.n_grains, L, cfg.rl_pitch, float(np.max(ys + rs)) + cfg.rl_y0)
    return Simulation(np.r_[xs, x], np.r_[ys, y], np.r_[rs, d / 2],
                      np.r_[ms, G.masses(d, cfg.size_dist, cfg.d_min, cfg.d_max)],
                      np.r_[np.ones(len(xs)), np.zeros(cfg.n_grains)], L, cfg.model(), alpha)


def prepare_rl(cfg: PrepareConfig, rng, ckpt=None):
    got = ckpt.load_sim("rl_natural") if ckpt else None
    if got:
        sim, info, arr = got
        x0 = arr["x0"]
    else:
        sim = _rained(cfg, rng, cfg.alpha)
        x0 = sim.unwrapped_x()
        info = {}
    try:
        if not got:
            info.update(_natural(sim, cfg, cfg.max_time, "RL"))
            if ckpt:
                ckpt.save_sim("rl_natural", sim, info, {"x0": x0})
        outcome = _settle(sim, cfg, cfg.max_time, "RL", info, natural_first=False)
    except SimulationError as err:
        outcome = _runaway(sim, err, info)
    info["t_settle"] = sim.time
    info["mean_travel_L"] = _mobile_disp(sim, x0) / sim.L
    return sim, outcome, info


def prepare_av(cfg: PrepareConfig, rng, ckpt=None):
    got = ckpt.load_sim("av_flowed") if ckpt else None
    if got:
        sim, info, arr = got
        return _av_stop(sim, cfg, info, arr["x0"])
    sim = _rained(cfg, rng, cfg.av_flow_alpha)
    L = sim.L
    x0 = sim.unwrapped_x()
    last = _time.monotonic()
    ke_t, ke = [], []
    steady = np.nan
    while True:
        sim.run(2000 - sim.step % 2000)
        travel = _mobile_disp(sim, x0) / L
        ke_t.append(sim.time)
        ke.append(sim.kinetic_energy() / cfg.n_grains)
        if _time.monotonic() - last > 5.0:
            log.info("AV flow: t %.1f  mean travel %.2f L  KE/grain %.3g", sim.time, travel, ke[-1])
            last = _time.monotonic()
        steady = _ke_drift(np.array(ke_t), np.array(ke), cfg.av_steady_window)
        if (travel >= cfg.av_flow_lengths and sim.time >= cfg.av_min_flow_time
                and abs(steady) < cfg.av_steady_tol):
            break
        if sim.time > cfg.av_max_flow_time:
            raise RuntimeError(
                f"AV: after {sim.time:.0f} time units at {cfg.av_flow_alpha} deg the flow travelled "
                f"{travel:.2f} L and its kinetic energy still drifts by {steady:+.1%} per window: "
                "it is not a steady flow; choose another av_flow_alpha (above alpha_c, below the "
                "angle where flows accelerate) or a longer av_max_flow_time")
    info = {"flow_time": sim.time, "flow_travel_L": travel, "flow_ke_per_grain": ke[-1],
            "flow_ke_drift": steady}
    if ckpt:
        ckpt.save_sim("av_flowed", sim, info, {"x0": x0})
    return _av_stop(sim, cfg, info, x0)


def _ke_drift(t, ke, window):
    """Relative change of the mean kinetic energy between the last two windows of length
    ``window`` (NaN until two windows exist): the AV steadiness measure."""
    if t.size == 0 or t[-1] - t[0] < 2 * window:
        return np.nan
    last = ke[t > t[-1] - window].mean()
    prev = ke[(t > t[-1] - 2 * window) & (t <= t[-1] - window)].mean()
    return float(last / prev - 1.0)


def _av_stop(sim, cfg, info, x0):
    """Tilt abruptly to alpha; damp the whole system for av_quench_time; release it and let
    its own dynamics decide (module docstring): static, or flowing at max_time after the tilt."""
    t_tilt = sim.time
    t_end = t_tilt + cfg.max_time
    sim.set_alpha(cfg.alpha)
    nmob = max(1, int(np.sum(sim.fixed == 0)))
    try:
        sim.run(int(round(cfg.av_quench_time / sim.dt)), gamma=cfg.gamma_relax)
        info["ke_quenched"] = sim.kinetic_energy() / nmob
        t_armed = sim.time + cfg.release_time
        _natural(sim, cfg, t_end, "AV", t_armed=t_armed)
        info["ke_released"] = sim.kinetic_energy() / nmob
        info["t_switch"] = sim.time - t_tilt
        outcome = _settle(sim, cfg, t_end, "AV", info, natural_first=False)
    except SimulationError as err:
        outcome = _runaway(sim, err, info)
    info["t_settle"] = sim.time - t_tilt
    info["mean_travel_L"] = _mobile_disp(sim, x0) / sim.L
    return sim, outcome, info


def _drop_height(xn, rn, x, y, r, L):
    dx = x - xn
    dx -= L * np.rint(dx / L)
    close = np.abs(dx) < r + rn
    if not close.any():
        return rn
    return float(np.max(y[close] + np.sqrt((r[close] + rn) ** 2 - dx[close] ** 2)))


class _GrainStore:
    """Global arrays of the GG layer being built, with the tangential springs as a dict."""

    def __init__(self, xs, ys, rs, ms, n_total):
        n0 = len(xs)
        cap = n0 + n_total
        self.x = np.zeros(cap); self.y = np.zeros(cap); self.r = np.zeros(cap); self.m = np.zeros(cap)
        self.vx = np.zeros(cap); self.vy = np.zeros(cap); self.w = np.zeros(cap)
        self.img = np.zeros(cap, np.int64)
        self.fixed = np.zeros(cap, np.uint8)
        self.x[:n0], self.y[:n0], self.r[:n0], self.m[:n0] = xs, ys, rs, ms
        self.fixed[:n0] = 1
        self.n = n0
        self.springs: dict[tuple[int, int], float] = {}

    def add(self, x, y, r, m):
        k = self.n
        self.x[k], self.y[k], self.r[k], self.m[k] = x, y, r, m
        self.vx[k] = self.vy[k] = self.w[k] = 0.0
        self.n += 1
        return k

    def simulation(self, idx, hold, model, alpha, L):
        """Simulation of grains idx (global indices, sorted); those in ``hold`` fixed."""
        fixed = self.fixed[idx].copy()
        fixed[hold] = 1
        sim = Simulation(self.x[idx], self.y[idx], self.r[idx], self.m[idx], fixed, L, model, alpha,
                         self.vx[idx], self.vy[idx], self.w[idx], y_lo=-5.0,
                         y_hi=float(np.max(self.y[idx])) + 100.0)
        sim.img[:] = self.img[idx]
        loc = {int(g): k for k, g in enumerate(idx)}
        si, sj, sx = [], [], []
        for (a, b), v in self.springs.items():
            if a in loc and b in loc:
                si.append(loc[a]); sj.append(loc[b]); sx.append(v)
        if si:
            si = np.array(si); sj = np.array(sj); sx = np.array(sx)
            o = np.lexsort((sj, si))
            sim.xi = K.carry_history(si[o], sj[o], sx[o], sim.pi, sim.pj)
            sim._compute_forces(update_history=False)
        return sim

    _ARRAYS = ("x", "y", "r", "m", "vx", "vy", "w", "img", "fixed")

    def to_arrays(self):
        out = {k: getattr(self, k)[:self.n] for k in self._ARRAYS}
        keys = sorted(self.springs)
        out["spring_i"] = np.array([k[0] for k in keys], np.int64)
        out["spring_j"] = np.array([k[1] for k in keys], np.int64)
        out["spring_xi"] = np.array([self.springs[k] for k in keys], float)
        return out

    def restore(self, arr):
        n = len(arr["x"])
        for k in self._ARRAYS:
            getattr(self, k)[:n] = arr[k]
        self.n = n
        self.springs = {(int(a), int(b)): float(v)
                        for a, b, v in zip(arr["spring_i"], arr["spring_j"], arr["spring_xi"])}

    def write_back(self, sim, idx, movable):
        """Copy the moved grains and the springs touching them back into the store."""
        mv = idx[movable]
        self.x[mv] = sim.x[movable]; self.y[mv] = sim.y[movable]
        self.vx[mv] = sim.vx[movable]; self.vy[mv] = sim.vy[movable]; self.w[mv] = sim.w[movable]
        self.img[mv] = sim.img[movable]
        mvset = set(int(g) for g in mv)
        for key in [k for k in self.springs if k[0] in mvset or k[1] in mvset]:
            del self.springs[key]
        for a, b, v in zip(sim.pi, sim.pj, sim.xi):
            if v != 0.0 and (movable[a] or movable[b]):
                ga, gb = int(idx[a]), int(idx[b])
                self.springs[(min(ga, gb), max(ga, gb))] = float(v)


_GG_COUNTERS = ("drop_regions", "drop_unsettled", "global_relaxations", "global_steps",
                "global_wall")


def _relax_whole(store, model, cfg, crit, L):
    """Whole deposit relaxed under the drops' damping and criterion (``gg_global_rows``):
    returns (simulated time, steps, wall seconds)."""
    t0 = _time.perf_counter()
    idx = np.arange(store.n)
    sim = store.simulation(idx, np.zeros(store.n, bool), model, cfg.alpha, L)
    while sim.time < cfg.gg_max_drop_time:
        if sim.run(500, gamma=cfg.gg_gamma, criterion=crit)[0] == "static":
            break
    store.write_back(sim, idx, sim.fixed == 0)
    return sim.time, sim.step, _time.perf_counter() - t0


def prepare_gg(cfg: PrepareConfig, rng, ckpt=None):
    L, (xs, ys, rs, ms), d = _substrate_and_sizes(cfg, rng)
    mass = G.masses(d, cfg.size_dist, cfg.d_min, cfg.d_max)
    xdrop = rng.uniform(0.0, L, cfg.n_grains)
    store = _GrainStore(xs, ys, rs, ms, cfg.n_grains)
    model = cfg.model()
    drop_crit = StaticCriterion(cfg.gg_force_tol, 1e-6, cfg.gg_hold_time, check_every=10)
    stats = {"drop_steps": [], **{k: 0 for k in _GG_COUNTERS}}
    drops = []
    last = _time.monotonic()
    t_sim = 0.0
    k_start = 0
    global_every = max(1, round(cfg.gg_global_rows * L / float(np.mean(d)))) if cfg.gg_global_rows > 0 else 0
    got = ckpt.load_arrays("gg_drops") if ckpt else None
    if got:
        arr, saved = got
        store.restore(arr)
        drops = [tuple(p) for p in arr["drops"]]
        stats = {"drop_steps": list(arr["drop_steps"]), **{k: saved[k] for k in _GG_COUNTERS}}
        t_sim, k_start = saved["t_sim"], saved["k"] + 1
    for k in range(k_start, cfg.n_grains):
        rn = 0.5 * d[k]
        yn = _drop_height(xdrop[k], rn, store.x[:store.n], store.y[:store.n], store.r[:store.n], L) + cfg.gg_gap
        g = store.add(xdrop[k], yn, rn, mass[k])
        drops.append((xdrop[k], yn))
        steps = 0
        settled = False
        t_drop = 0.0
        while not settled and t_drop < cfg.gg_max_drop_time:
            n = store.n
            if cfg.gg_scheme == "full":
                idx = np.arange(n)
                hold = np.zeros(n, bool)
            else:
                dx = store.x[:n] - store.x[g]
                dx -= L * np.rint(dx / L)
                dist = np.hypot(dx, store.y[:n] - store.y[g])
                idx = np.flatnonzero(dist < cfg.gg_active_radius + cfg.gg_shell)
                hold = dist[idx] >= cfg.gg_active_radius
            sim = store.simulation(idx, hold, model, cfg.alpha, L)
            movable = sim.fixed == 0
            lg = int(np.searchsorted(idx, g))
            x_start, y_start = sim.x[lg], sim.y[lg]
            ux0, y0 = sim.unwrapped_x()[movable], sim.y[movable]
            stats["drop_regions"] += 1
            # relax in chunks; leave the region when the new grain has moved too far in it,
            # or when any moving grain could reach grains left out of the region (they would
            # overlap without a contact force): then the region is drawn again around it
            while True:
                status, _ = sim.run(500, gamma=cfg.gg_gamma, criterion=drop_crit)
                ddx = sim.x[lg] - x_start
                ddx -= L * np.rint(ddx / L)
                moved = math.hypot(ddx, sim.y[lg] - y_start)
                if status == "static":
                    settled = True
                    break
                if cfg.gg_scheme == "local":
                    spread = np.max(np.hypot(sim.unwrapped_x()[movable] - ux0, sim.y[movable] - y0))
                    if moved > 0.5 * cfg.gg_active_radius or spread > 0.4 * cfg.gg_shell:
                        break
                if t_drop + sim.time > cfg.gg_max_drop_time:
                    break
            t_drop += sim.time
            steps += sim.step
            store.write_back(sim, idx, movable)
        if (cfg.gg_scheme == "local" and global_every and (k + 1) % global_every == 0
                and k + 1 < cfg.n_grains):
            t_glob, st_glob, wall_glob = _relax_whole(store, model, cfg, drop_crit, L)
            t_drop += t_glob
            stats["global_relaxations"] += 1
            stats["global_steps"] += st_glob
            stats["global_wall"] += wall_glob
        t_sim += t_drop
        if not settled:
            stats["drop_unsettled"] += 1
        stats["drop_steps"].append(steps)
        if ckpt and (k + 1) % cfg.gg_checkpoint_every == 0 and k + 1 < cfg.n_grains:
            arr = store.to_arrays()
            arr.update(drops=np.asarray(drops), drop_steps=np.asarray(stats["drop_steps"], np.int64))
            ckpt.save_arrays("gg_drops", arr, {"k": k, "t_sim": t_sim,
                                               **{q: stats[q] for q in _GG_COUNTERS}})
        if _time.monotonic() - last > 5.0:
            log.info("GG: %d / %d grains dropped, simulated time %.1f", k + 1, cfg.n_grains, t_sim)
            last = _time.monotonic()
    idx = np.arange(store.n)
    sim = store.simulation(idx, np.zeros(store.n, bool), model, cfg.alpha, L)
    ds = np.asarray(stats["drop_steps"], float)
    info = {"drop_sim_time": t_sim, "drop_steps_mean": float(ds.mean()), "drop_steps_max": float(ds.max()),
            "drop_regions": stats["drop_regions"], "drops_unsettled": stats["drop_unsettled"],
            "global_relaxations": stats["global_relaxations"], "global_steps": stats["global_steps"],
            "global_wall": stats["global_wall"]}
    try:
        outcome = _settle(sim, cfg, cfg.max_time, "GG final", info)
    except SimulationError as err:
        outcome = _runaway(sim, err, info)
    info["t_settle"] = sim.time
    sim.gg_drops = np.asarray(drops)
    return sim, outcome, info


PROTOCOLS = {"GG": prepare_gg, "RL": prepare_rl, "AV": prepare_av}
