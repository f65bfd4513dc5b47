"""RL, rain-like: all N grains start at rest on a regular lattice of pitch ``rl_pitch``
(> the largest diameter: no contacts), its lowest row ``rl_y0`` above the substrate's top;
gravity acts from t = 0 and the layer settles as in :mod:`.settle`. Simulation frame and
reduced units of docs/conventions.md.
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
        outcome = runaway(sim, err, info)
    info["t_settle"] = sim.time
    info["mean_travel_L"] = mean_travel(sim, x0) / sim.L
    layer_vars = {}
    watch.record(info, layer_vars)
    return sim, outcome, info, layer_vars
