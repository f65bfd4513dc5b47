"""RL, rain-like: all N grains start at rest on a regular lattice of pitch ``rl_pitch``
(> the largest diameter: no contacts), its lowest row ``rl_y0`` above the substrate's top;
gravity acts from t = 0 and the layer settles as in :mod:`.settle`. Simulation frame and
reduced units of docs/conventions.md.

A failure of the integration while the grains still fall (their mean speed normal to the
slope above their mean downhill speed) is raised again with what to change; it is never
taken for a runaway flow (:func:`.settle.runaway`). It is what a thick layer meets at the
default stiffness: at h ~ 48 <d> (N = 4800, aspect 1/2) and kn = 1e3 <m> g/<d> the rows that
land around t ~ 7-9 compress the bottom rows beyond half a radius (docs/alpha_c.md).
"""
from __future__ import annotations

import numpy as np

from ..dem.engine import Simulation, SimulationError
from .box import grain_masses, substrate_and_sizes
from .flowing import FlowWatch
from .settings import PrepareConfig
from .settle import mean_travel, own_dynamics, runaway, settle


def lattice(n, L, pitch, y0):
    """(x, y) of n sites on rows of round-down(L / pitch) sites evenly spread along the
    period, the rows pitch apart from height y0 up."""
    ncol = max(1, int(L / pitch))
    k = np.arange(n)
    return (k % ncol + 0.5) * (L / ncol), y0 + (k // ncol) * pitch


def still_falling(sim: Simulation) -> bool:
    """True while the mobile grains' mean speed normal to the slope exceeds their mean
    downhill speed (simulation frame): a rain that has not landed, not a flow."""
    mob = sim.fixed == 0
    if not mob.any():
        return False
    return abs(float(np.mean(sim.vy[mob]))) > abs(float(np.mean(sim.vx[mob])))


def raise_if_falling(sim: Simulation, err: SimulationError):
    """Raise ``err`` again, with what to change (module docstring), if the grains still
    fall (:func:`still_falling`); return otherwise."""
    if still_falling(sim):
        raise SimulationError(
            f"{err} -- at t {sim.time:.2f}, while the rain still falls (mean normal speed above "
            "the mean downhill speed): its impacts compress the deposit beyond the engine's "
            "limit at this stiffness; a layer this thick needs a stiffer contact (kn) or a "
            "gentler deposition than the rain", code=err.code) from err


def landed_or_raise(sim: Simulation, err: SimulationError, info: dict) -> str:
    """:func:`.settle.runaway` for a layer that has landed; for one still falling, the
    failure raised again with what to change (:func:`raise_if_falling`)."""
    raise_if_falling(sim, err)
    return runaway(sim, err, info)


def rained(cfg: PrepareConfig, rng, alpha: float) -> Simulation:
    """Substrate and grains at rest on the lattice at tilt alpha (RL's start, also AV's)."""
    L, (xs, ys, rs, ms), d = substrate_and_sizes(cfg, rng)
    x, y = lattice(cfg.n_grains, L, cfg.rl_pitch, float(np.max(ys + rs)) + cfg.rl_y0)
    return Simulation(np.r_[xs, x], np.r_[ys, y], np.r_[rs, d / 2],
                      np.r_[ms, grain_masses(cfg, d)],
                      np.r_[np.ones(len(xs)), np.zeros(cfg.n_grains)], L, cfg.model(), alpha)


def prepare_rl(cfg: PrepareConfig, rng, ckpt=None):
    """The RL layer: (Simulation, outcome, info, {}) (see :mod:`.protocols`). Checkpoint
    stage ``rl_natural`` after the rain's own dynamics."""
    got = ckpt.load_sim("rl_natural") if ckpt else None
    watch = FlowWatch(cfg)
    if got:
        sim, info, arr = got
        x0 = arr["x0"]
        watch.restore(arr, info.pop("flow_watch"))
    else:
        sim = rained(cfg, rng, cfg.alpha)
        x0 = sim.unwrapped_x()
        info = {}
    try:
        if not got:
            info.update(own_dynamics(sim, cfg, cfg.max_time, "RL", watch=watch))
            if ckpt:
                warr, winfo = watch.state()
                ckpt.save_sim("rl_natural", sim, {**info, "flow_watch": winfo}, {"x0": x0, **warr})
        outcome = settle(sim, cfg, cfg.max_time, "RL", info, own_first=False, watch=watch)
    except SimulationError as err:
        outcome = landed_or_raise(sim, err, info)
    info["t_settle"] = sim.time
    info["mean_travel_L"] = mean_travel(sim, x0) / sim.L
    layer_vars = {}
    watch.record(info, layer_vars)
    return sim, outcome, info, layer_vars
