"""RL, rain-like: all N grains start at rest on a regular lattice of pitch ``rl_pitch``
(> the largest diameter: no contacts), its lowest row ``rl_y0`` above the substrate's top;
gravity acts from t = 0 and the layer settles as in :mod:`.settle`. Simulation frame and
reduced units of docs/conventions.md.

A failure of the integration while the grains still fall (their mean speed normal to the
slope above their mean downhill speed) is raised again with what to change; it is never
taken for a runaway flow (:func:`.settle.runaway`). It is what a thick layer meets at the
default stiffness: at h ~ 48 <d> (N = 4800, aspect 1/2) and kn = 1e3 <m> g/<d> the rows that
land around t ~ 7-9 compress the bottom rows beyond half a radius (docs/alpha_c.md).
``rl_slices`` (:func:`rained`) rains such a layer in successive slices instead.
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


def run_rain(sim: Simulation, steps: int):
    """``sim.run(steps)``, a failure while the grains still fall raised with what to change
    (:func:`raise_if_falling`), any other as it came."""
    try:
        sim.run(steps)
    except SimulationError as err:
        raise_if_falling(sim, err)
        raise


def landed_or_raise(sim: Simulation, err: SimulationError, info: dict) -> str:
    """:func:`.settle.runaway` for a layer that has landed; for one still falling, the
    failure raised again with what to change (:func:`raise_if_falling`)."""
    raise_if_falling(sim, err)
    return runaway(sim, err, info)


def rained(cfg: PrepareConfig, rng, alpha: float) -> Simulation:
    """Substrate and grains at rest on the lattice at tilt alpha (RL's start, also AV's).
    With ``rl_slices`` K > 1 (a gentler deposition for thick layers, off by default) the
    lattice's rows are cut into K slices of about equal size, bottom first: the first slice
    alone falls for ``rl_slice_time``, then the next is added at rest, its lowest row
    ``rl_y0`` above the highest grain, and so on; the Simulation returned holds the last
    slice at rest in the air, as K = 1 holds the whole lattice. The grains keep the indices
    and sizes of K = 1 (the same random numbers)."""
    L, (xs, ys, rs, ms), d = substrate_and_sizes(cfg, rng)
    base_top = float(np.max(ys + rs))
    x, y = lattice(cfg.n_grains, L, cfg.rl_pitch, base_top + cfg.rl_y0)
    m = grain_masses(cfg, d)
    k_slices = min(cfg.rl_slices, cfg.n_grains)
    if k_slices <= 1:
        return Simulation(np.r_[xs, x], np.r_[ys, y], np.r_[rs, d / 2], np.r_[ms, m],
                          np.r_[np.ones(len(xs)), np.zeros(cfg.n_grains)], L, cfg.model(), alpha)
    ncol = max(1, int(L / cfg.rl_pitch))
    rows = -(-cfg.n_grains // ncol)
    cut = [min(cfg.n_grains, ncol * round(rows * k / k_slices)) for k in range(k_slices + 1)]
    a, b = cut[0], cut[1]
    sim = Simulation(np.r_[xs, x[a:b]], np.r_[ys, y[a:b]], np.r_[rs, d[a:b] / 2],
                     np.r_[ms, m[a:b]], np.r_[np.ones(len(xs)), np.zeros(b - a)], L,
                     cfg.model(), alpha)
    for a, b in zip(cut[1:-1], cut[2:]):
        if b <= a:
            continue
        run_rain(sim, max(1, int(round(cfg.rl_slice_time / sim.dt))))
        mob = sim.fixed == 0
        top = float(np.max(sim.y[mob] + sim.radius[mob]))
        lift = top + cfg.rl_y0 - float(np.min(y[a:b]))
        sim = sim.with_grains(x[a:b], y[a:b] + lift, d[a:b] / 2, m[a:b])
    return sim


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
