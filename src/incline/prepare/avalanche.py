"""AV, avalanched: an RL-like start (:func:`.rain.rained`) at the steep angle
``av_flow_alpha``, chosen above alpha_c and low enough for a steady flow (measured choices:
docs/prepare.md). The flow runs until it is steady - the mean kinetic energy over the last
``av_steady_window`` time units differs by less than ``av_steady_tol`` (relative) from the
window before - and the grains' mean displacement along x has reached ``av_flow_lengths``
system lengths, after at least ``av_min_flow_time`` (an error past ``av_max_flow_time``).
Then alpha is set abruptly to the target angle and the kinetic energy of the whole system
is reduced, as ``av_arrest`` says:

* ``damp_release`` (default): the global viscous damping -gamma m v, -gamma I w (gamma =
  ``av_quench_gamma``, or gamma_relax where that is 0) applied to every grain for
  ``av_quench_time``. The damping is then released and the layer evolves under its own
  dynamics, as an RL layer after its rain; the quench switch of :mod:`.settle` is armed
  only after ``release_time`` of own dynamics, so that a layer the damping merely slowed
  down has time to show that it accelerates again; then the common quench and release
  check. Longer or stronger damping: a larger av_quench_time or av_quench_gamma.
* ``zero_velocities``: every velocity and spin set to zero at the tilt (positions and
  tangential springs kept), then own dynamics as above (switch armed after release_time).
* ``until_static``: the same global damping from the tilt until the static criterion
  holds (or max_time: ``flowing``), then the common release check and what follows it.

In every mode the release check decides: a layer is static only if it holds under its
own dynamics. max_time counts from the tilt. Simulation frame and reduced units of
docs/conventions.md (times in sqrt(<d>/g), energies per grain in <m> g <d>).
"""
from __future__ import annotations

import logging
import time as _time

import numpy as np

from ..dem.engine import Simulation, SimulationError
from ..dem.state import simulation_from_state, state_dataset
from .rain import rained, run_rain
from .flowing import FlowWatch
from .settings import PrepareConfig
from .settle import mean_travel, own_dynamics, runaway, settle

log = logging.getLogger("incline.prepare")


def prepare_av(cfg: PrepareConfig, rng, ckpt=None):
    """The AV layer: (Simulation, outcome, info, layer variables) (see :mod:`.protocols`).
    Checkpoint stage ``av_flowed`` after the steady flow, before the tilt; the flow stage
    is read from, or computed into, ``ckpt.flow_store`` where there is one."""
    got = ckpt.load_sim("av_flowed") if ckpt else None
    if got:
        sim, info, arr = got
        return tilt_and_settle(sim, cfg, info, arr["x0"])
    store = ckpt.flow_store if ckpt else None
    if store is None:
        sim, info, x0 = av_flow(cfg, rng)
    else:   # the flow stage shared with the layers of other angles (:mod:`.flow_store`)
        with store.locked():
            got = store.load()
            if got:
                sim, info, arr = got
                x0 = arr["x0"]
            else:
                sim, info, x0 = av_flow(cfg, rng)
                store.save(sim, info, {"x0": x0})
        # provenance, not a result: this job did not simulate the flow (its cost, its
        # wall_time, and what `incline resources` fits to them, leave the flow out)
        info["flow_from_store"] = 1.0 if got else 0.0
    if ckpt:
        ckpt.save_sim("av_flowed", sim, info, {"x0": x0})
    return tilt_and_settle(sim, cfg, info, x0)


def av_flow(cfg: PrepareConfig, rng, on_chunk=None):
    """The rained layer at av_flow_alpha flowed until steady and av_flow_lengths travelled
    (module docstring): (Simulation, info, unwrapped x at the start of the flow). It does
    not depend on cfg.alpha. ``on_chunk(sim)``, if given, is called after every chunk of
    2000 steps (a watch for benchmarks; it must not change the simulation)."""
    sim = rained(cfg, rng, cfg.av_flow_alpha)
    L = sim.L
    x0 = sim.unwrapped_x()
    last = _time.monotonic()
    ke_t, ke = [], []
    steady = np.nan
    while True:
        run_rain(sim, 2000 - sim.step % 2000)
        travel = mean_travel(sim, x0) / L
        ke_t.append(sim.time)
        ke.append(sim.kinetic_energy() / cfg.n_grains)
        if on_chunk is not None:
            on_chunk(sim)
        if _time.monotonic() - last > 5.0:
            log.info("AV flow: t %.1f  mean travel %.2f L  KE/grain %.3g", sim.time, travel, ke[-1])
            last = _time.monotonic()
        steady = ke_drift(np.array(ke_t), np.array(ke), cfg.av_steady_window)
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
    return sim, info, x0


def ke_drift(t, ke, window):
    """Relative change of the mean kinetic energy between the last two windows of length
    ``window`` (NaN until two windows exist): the AV steadiness measure."""
    if t.size == 0 or t[-1] - t[0] < 2 * window:
        return np.nan
    last = ke[t > t[-1] - window].mean()
    prev = ke[(t > t[-1] - 2 * window) & (t <= t[-1] - window)].mean()
    return float(last / prev - 1.0)


def arrest_gamma(cfg: PrepareConfig) -> float:
    """The damping rate of the AV arrest: av_quench_gamma, or gamma_relax where it is 0."""
    return cfg.av_quench_gamma if cfg.av_quench_gamma > 0 else cfg.gamma_relax


def at_rest(sim: Simulation) -> Simulation:
    """The same state (positions, springs, image counters, time, step) with every velocity
    and spin set to zero (the zero_velocities arrest), through the engine's state file
    format; its forces are recomputed by the caller's set_alpha."""
    ds = state_dataset(sim)
    for k in ("vx", "vy", "w"):
        ds[k] = ds[k] * 0.0
    return simulation_from_state(ds)


def tilt_and_settle(sim, cfg, info, x0):
    """Tilt abruptly to alpha, arrest the layer as av_arrest says (module docstring) and let
    its own dynamics decide: static, or flowing at max_time after the tilt. Returns
    (Simulation, outcome, info, layer variables): the Simulation is a new one for
    zero_velocities."""
    t_tilt = sim.time
    t_end = t_tilt + cfg.max_time
    if cfg.av_arrest == "zero_velocities":
        info["ke_arrested_from"] = sim.kinetic_energy() / max(1, int(np.sum(sim.fixed == 0)))
        sim = at_rest(sim)
    sim.set_alpha(cfg.alpha)
    nmob = max(1, int(np.sum(sim.fixed == 0)))
    watch = FlowWatch(cfg, t0=t_tilt)
    try:
        if cfg.av_arrest == "until_static":
            outcome = sim.run_to_static(cfg.max_time, gamma=arrest_gamma(cfg),
                                        criterion=cfg.criterion(), label="AV arrest")
            info["ke_quenched"] = sim.kinetic_energy() / nmob
            info["t_switch"] = sim.time - t_tilt
            if outcome == "static":   # the release check and what follows
                outcome = settle(sim, cfg, t_end, "AV", info, own_first=False, watch=watch)
            else:
                info["release_checks"] = 0
        else:
            if cfg.av_arrest == "damp_release":
                sim.run(int(round(cfg.av_quench_time / sim.dt)), gamma=arrest_gamma(cfg))
            info["ke_quenched"] = sim.kinetic_energy() / nmob
            t_armed = sim.time + cfg.release_time
            own_dynamics(sim, cfg, t_end, "AV", t_armed=t_armed, watch=watch)
            info["ke_released"] = sim.kinetic_energy() / nmob
            info["t_switch"] = sim.time - t_tilt
            outcome = settle(sim, cfg, t_end, "AV", info, own_first=False, watch=watch)
    except SimulationError as err:
        outcome = runaway(sim, err, info)
    info["t_settle"] = sim.time - t_tilt
    info["mean_travel_L"] = mean_travel(sim, x0) / sim.L
    layer_vars = {}
    watch.record(info, layer_vars)
    return sim, outcome, info, layer_vars
