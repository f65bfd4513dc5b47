"""The end common to every protocol: from the protocol's own dynamics to a static layer, or
to the outcome ``flowing`` at the time limit. Simulation frame and reduced units of
docs/conventions.md; kinetic energies per mobile grain in <m> g <d>, times in sqrt(<d>/g).

* Own dynamics (:func:`own_dynamics`): contact damping only, until the kinetic energy per
  grain falls below ``ke_switch``.
* Quench (:func:`quench`): a global viscous damping -gamma m v, -gamma I w (gamma =
  ``gamma_relax``) until the static criterion (``incline.dem.engine.StaticCriterion``)
  holds. It kills the layer's slowly decaying collective "breathing" mode; a layer still
  flowing never gets below ke_switch and so is never quenched. Why ke_switch must be small
  is measured in docs/dem.md (benchmarks/relaxation.py).
* Release check (:func:`release_check`): the damping is switched off for ``release_time``
  of the layer's own dynamics; the layer is ``static`` only if its kinetic energy per
  grain stays below ke_switch all that time (it is then quenched once more to the static
  criterion, which it nearly meets already); otherwise its own dynamics go on (switch,
  quench, check again). So the outcome never rests on the damping: a damped layer above
  its stopping angle creeps at the terminal velocity g (sin alpha - mu_eff cos alpha) /
  gamma and could jam after a time set only by how long one waits (docs/prepare.md).
* Time limit: the simulated time of the settling stage is capped by ``max_time``; beyond
  it the outcome is ``flowing`` (how the default was chosen: docs/prepare.md).
* Flowing recognised early (:mod:`.flowing`, ``flow_detect``): a watch sampled at every
  own-dynamics chunk may call the layer ``flowing`` before max_time (mode "on"), or only
  record when it would have (mode "shadow").
* Runaway flows (:func:`runaway`): well above alpha_c a layer can accelerate until impacts
  overlap more than the engine allows or a grain is thrown out of the box. If that
  happens while the mobile grains' mean downhill velocity exceeds ``RUNAWAY_VX``, the
  outcome is ``flowing`` with ``info_runaway_time``; any other failure is raised.

Runs go in chunks that end on multiples of the global step count, so that a run resumed
from a checkpoint takes the same steps.
"""
from __future__ import annotations

import logging
import time as _time

import numpy as np

from ..dem.engine import ERR_BOX, ERR_OVERLAP, Simulation, SimulationError
from .flowing import FlowWatch
from .settings import PrepareConfig

log = logging.getLogger("incline.prepare")

RUNAWAY_VX = 1.0      # sqrt(g <d>): mean downhill velocity of a runaway flow (module docstring)


def own_dynamics(sim: Simulation, cfg: PrepareConfig, t_budget: float, label: str,
                 t_armed: float = 0.0, watch: FlowWatch | None = None) -> dict:
    """The protocol's own dynamics (contact damping only) until KE/grain < ke_switch (checked
    only once sim.time >= t_armed) or simulated time t_budget, or until ``watch`` (a
    :class:`.flowing.FlowWatch`, sampled at every chunk end) calls the layer flowing in
    mode "on"; returns {"t_switch": time}."""
    chunk = 2000
    last = _time.monotonic()
    nmob = max(1, int(np.sum(sim.fixed == 0)))
    t_end = t_budget
    if watch is not None:
        watch.start_stretch(sim.time)
    while sim.time < t_end - 0.5 * sim.dt:
        n = min(chunk - sim.step % chunk, int(round((t_end - sim.time) / sim.dt)))
        sim.run(n)
        if watch is not None and watch.sample(sim):
            log.info("%s: t %.1f  called flowing (steady flow)", label, sim.time)
            break
        ke = sim.kinetic_energy() / nmob
        if _time.monotonic() - last > 5.0:
            log.info("%s: step %d  t %.1f  KE/grain %.3g", label, sim.step, sim.time, ke)
            last = _time.monotonic()
        if ke < cfg.ke_switch and sim.step % chunk == 0 and sim.time >= t_armed:
            break
    return {"t_switch": sim.time}


def quench(sim: Simulation, cfg: PrepareConfig, t_end: float, label: str) -> str:
    """Global damping until static (returns "static") or simulated time t_end ("flowing")."""
    remaining = t_end - sim.time
    if remaining <= 0.5 * sim.dt:
        return "flowing"
    return sim.run_to_static(remaining, gamma=cfg.gamma_relax, criterion=cfg.criterion(), label=label)


def release_check(sim: Simulation, cfg: PrepareConfig, t_end: float) -> tuple[bool, float, float]:
    """Own dynamics (no global damping) for release_time, or to t_end; True if the kinetic
    energy per grain stayed below ke_switch at every chunk end. Returns (held, largest
    KE/grain seen, largest grain displacement in <d>)."""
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


def runaway(sim: Simulation, err: SimulationError, info: dict) -> str:
    """Outcome ``flowing`` for a flow that accelerated until the integration failed (overlap
    or a grain out of the box while the mobile grains' mean vx > RUNAWAY_VX; records
    runaway_time and runaway_vx in info); re-raises any other failure."""
    mob = sim.fixed == 0
    vx = float(np.mean(sim.vx[mob])) if mob.any() else 0.0
    if err.code not in (ERR_OVERLAP, ERR_BOX) or not vx > RUNAWAY_VX:
        raise err
    log.warning("runaway flow at t %.1f (mean vx %.2f): %s; outcome flowing", sim.time, vx, err)
    info.update(runaway_time=sim.time, runaway_vx=vx)
    return "flowing"


def settle(sim: Simulation, cfg: PrepareConfig, t_end: float, label: str, info: dict,
           t_armed: float = 0.0, own_first: bool = True, watch: FlowWatch | None = None) -> str:
    """Own dynamics until KE/grain < ke_switch (not before t_armed; skipped the first time
    when own_first is False), quench, release check; repeated until the layer holds
    ("static") or simulated time t_end ("flowing"), or until ``watch`` calls it flowing
    (mode "on", :mod:`.flowing`). Records in info the number of release checks and the
    last one's largest KE/grain and grain displacement."""
    checks = 0
    while True:
        if own_first:
            own_dynamics(sim, cfg, t_end, label, t_armed=t_armed, watch=watch)
        own_first = True
        if (sim.time >= t_end - 0.5 * sim.dt or (watch is not None and watch.stop)
                or quench(sim, cfg, t_end, label) == "flowing"):
            info["release_checks"] = checks
            return "flowing"
        held, ke_max, disp = release_check(sim, cfg, t_end)
        checks += 1
        info.update(release_checks=checks, release_ke_max=ke_max, release_disp=disp)
        if held:
            return quench(sim, cfg, t_end, label)
        log.info("%s: t %.1f  released layer moved again (KE/grain %.3g)", label, sim.time, ke_max)


def mean_travel(sim: Simulation, x0) -> float:
    """Mean displacement along x of the mobile grains since unwrapped positions x0, in <d>."""
    return float(np.mean((sim.unwrapped_x() - x0)[sim.fixed == 0]))
