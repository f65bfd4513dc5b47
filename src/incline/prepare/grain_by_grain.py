"""GG, grain by grain: grains are added one after the other, at rest, at a uniformly random
x, placed just above (gap ``gg_gap``) the highest grain or substrate disc under them.

Between drops only the grains near the new one are relaxed (the fast ``local`` scheme, an
``incline.dem.deposit.Deposit`` sub-region): grains within ``gg_active_radius`` of the
dropped grain move, those in a further shell of ``gg_shell`` are held fixed for the time of
the drop, the rest is left out; the region is drawn again around the new grain when it
has moved more than half the active radius, or when a moving grain has moved 0.4 shell
(it could reach grains left out of the region). The relaxation criterion between drops is
the static criterion with ``gg_force_tol`` held for ``gg_hold_time``, under a global
damping ``gg_gamma``, for at most ``gg_max_drop_time`` per drop. A local region never
passes on the weight it gains to the grains below it, so every ``gg_global_rows`` rows of
grains (that many times L / <d> drops) the whole deposit is relaxed once under the same
damping and criterion. After the last drop the whole layer settles like the others
(:mod:`.settle`). The drops themselves are damped: a dropped grain cannot gather speed
rolling down the slope, which an undamped deposit allows; the release check tests the
finished layer, not the deposition. ``gg_dynamics="own"`` relaxes each drop (and each
whole-deposit relaxation) under the layer's own dynamics instead: contact damping only
while the kinetic energy per mobile grain of the simulated region is at least
``ke_switch``, checked every chunk (:func:`chunk_steps`), then ``gg_gamma`` to the
criterion, as the common settling end does. ``gg_scheme="full"`` relaxes the whole layer after
every drop instead (the slow reference; ``benchmarks/gg_local_vs_full.py`` compares the
two, docs/prepare.md gives the figures and why the parameters are what they are).
``gg_dt_over_tc`` > 0 gives the drops and the whole-deposit relaxations their own time step
(their steps scale as 1 / dt); the final settle and the release check keep dt_over_tc.
A drop (or a whole-deposit relaxation) whose integration fails on an overlap or a grain out
of the box while its mobile grains' mean downhill velocity exceeds RUNAWAY_VX is a runaway
flow, as in the final settle (:func:`.settle.runaway`): the layer ends ``flowing`` with the
deposit as it stood (``info_runaway_drop``, the drop's index; seen with ``gg_dynamics="own"``
well above alpha_c, where undamped drops gather speed); any other failure is raised.
Simulation frame and reduced units of docs/conventions.md.
"""
from __future__ import annotations

import logging
import math
import time as _time

import numpy as np

from ..dem.deposit import Deposit
from ..dem.engine import SimulationError, StaticCriterion
from ..io import attrs
from .box import grain_masses, substrate_and_sizes
from .flowing import FlowWatch
from .settings import PrepareConfig
from .settle import runaway, settle

log = logging.getLogger("incline.prepare")

CHUNK = 500          # steps between the end tests of a drop region (and of its relaxation),
                     # at least; chunk_steps gives the length used
REPLAY_SPLIT = 10    # a replayed region's end test comes this many times more often
COUNTERS = ("drop_regions", "drop_unsettled", "drop_replays", "global_relaxations",
            "global_steps", "global_wall")


# What each whole-deposit relaxation did, kept as Layer variables ``gg_relax_<name>`` when
# ``flow_detect`` is not "off" (read only: the layer is the same bit for bit): per
# relaxation (dimension ``gg_relaxation``) and per sample, every chunk (chunk_steps) of it
# (``gg_relax_sample``). The data to tell a deposit that creeps under the drops' damping (it
# will flow) from one that settles, before the final settle. name: (dtype, dim, unit, what)
RELAX_RECORDS = {
    "drop": (np.int64, "gg_relaxation", "1", "index of the drop after which the whole deposit relaxed"),
    "time": (float, "gg_relaxation", "time", "simulated time of the relaxation"),
    "settled": (np.int64, "gg_relaxation", "1", "1 if it met the drop criterion, 0 if it ran to gg_max_drop_time"),
    "i": (np.int64, "gg_relax_sample", "1", "the sample's relaxation (index into gg_relaxation)"),
    "t": (float, "gg_relax_sample", "time", "time since the relaxation's start"),
    "ke": (float, "gg_relax_sample", "energy", "kinetic energy per mobile grain"),
    "vx": (float, "gg_relax_sample", "velocity", "mean downhill velocity of the mobile grains"),
}


def drop_height(xn, rn, x, y, r, L):
    """Height of the centre of a disc of radius rn lowered vertically at x = xn until it
    touches one of the discs (x, y, r) (period L along x); rn (resting on y = 0) if none is
    under it."""
    dx = x - xn
    dx -= L * np.rint(dx / L)
    close = np.abs(dx) < r + rn
    if not close.any():
        return rn
    return float(np.max(y[close] + np.sqrt((r[close] + rn) ** 2 - dx[close] ** 2)))


class RunawayDrop(Exception):
    """A drop (or whole-deposit relaxation) that ran away: ``info`` holds runaway_time (in
    the relaxation's own clock) and runaway_vx, as :func:`.settle.runaway` records them."""

    def __init__(self, info):
        super().__init__(f"GG drop ran away: {info}")
        self.info = info

    @classmethod
    def test(cls, sim, err):
        """The exception to raise for the failure ``err`` of ``sim``: a RunawayDrop where
        settle.runaway calls it a runaway flow; else settle.runaway re-raises ``err``."""
        info = {}
        runaway(sim, err, info)
        return cls(info)


def drop_criterion(cfg: PrepareConfig) -> StaticCriterion:
    """The relaxation criterion between drops (gg_force_tol held gg_hold_time)."""
    return StaticCriterion(cfg.gg_force_tol, 1e-6, cfg.gg_hold_time, check_every=10)


def chunk_steps(crit: StaticCriterion, dt: float) -> int:
    """Steps between the end tests of a drop region or of a whole-deposit relaxation: CHUNK,
    or twice the hold of ``crit`` (its hold_checks consecutive checks, in steps of dt) where
    that is longer. Each chunk counts the criterion's consecutive checks from zero, so the
    hold must fit in one: with chunks of CHUNK steps a hold longer than CHUNK could never be
    seen, and every drop ran to gg_max_drop_time (at the default dt_over_tc the hold of
    gg_hold_time 0.2 is 170 steps at kn = 1e3, 530 at kn = 1e4; docs/prepare.md). Where
    twice the hold fits in CHUNK (kn up to ~2.3e3 at the default dt) it is CHUNK, the
    steps and the layers those of the scheme before this rule, bit for bit."""
    return max(CHUNK, 2 * crit.hold_checks(dt) * crit.check_every)


def _switched(sim, cfg: PrepareConfig, own: bool) -> bool:
    """Whether a relaxation under the layer's own dynamics (``gg_dynamics="own"``) goes on
    without global damping: True while ``own`` and the kinetic energy per mobile grain of
    ``sim`` is at least ke_switch (the switch of the common settling end, :mod:`.settle`)."""
    return own and sim.kinetic_energy() / max(1, int(np.sum(sim.fixed == 0))) >= cfg.ke_switch


def relax_whole(deposit: Deposit, cfg: PrepareConfig, crit: StaticCriterion, samples=None):
    """The whole deposit relaxed under the drops' dynamics and criterion, for at most
    gg_max_drop_time (``gg_global_rows``): returns (simulated time, steps, wall seconds,
    settled). With ``samples`` (a list), every chunk (:func:`chunk_steps`) one (simulated
    time since the relaxation's start, kinetic energy per mobile grain in <m> g <d>, mean
    downhill velocity of the mobile grains in sqrt(g <d>)) is appended to it: what the
    deposit does while it relaxes, read only (the trajectory is the same with or without)."""
    t0 = _time.perf_counter()
    sim = deposit.simulation(cfg.drop_model(), cfg.alpha)
    own = cfg.gg_dynamics == "own"
    mob = sim.fixed == 0
    settled = False
    chunk = chunk_steps(crit, sim.dt)
    while sim.time < cfg.gg_max_drop_time:
        try:
            status = sim.run(chunk, gamma=0.0 if own else cfg.gg_gamma, criterion=crit)[0]
            settled = status == "static"
        except SimulationError as err:
            raise RunawayDrop.test(sim, err) from err
        if samples is not None:
            samples.append((sim.time, sim.kinetic_energy() / max(1, int(mob.sum())),
                            float(np.mean(sim.vx[mob])) if mob.any() else 0.0))
        if settled:
            break
        own = _switched(sim, cfg, own)
    deposit.write_back(sim)
    return sim.time, sim.step, _time.perf_counter() - t0, settled


def _region_chunk(sim, gamma: float, crit: StaticCriterion, chunk: int, piece: int, ended):
    """``chunk`` steps (:func:`chunk_steps`) of a drop region under the global damping
    ``gamma``, to the static criterion, run in pieces of ``piece`` steps: the criterion's
    count of consecutive checks is carried from piece to piece, so the steps and the checks
    are those of one run of ``chunk`` steps (the engine's checks fall on global step
    numbers); with piece < chunk it stops after the first piece at which ``ended()`` (the
    region's end test) holds. Returns the status ("static" or "done")."""
    held, done = 0, 0
    while True:
        n = min(piece, chunk - done)
        status, held = sim.run(n, gamma=gamma, criterion=crit, _held=held)
        done += n
        if status == "static" or done >= chunk or ended():
            return status


def _relax_drop(deposit: Deposit, g: int, cfg: PrepareConfig, crit: StaticCriterion, stats):
    """Relax the deposit after grain g was dropped (module docstring): returns (settled,
    simulated time, steps).

    A local region is valid only while no moving grain can reach a grain left out of it:
    its moving grains lie within gg_active_radius of g, the left-out ones beyond
    gg_active_radius + gg_shell, so a grain must travel gg_shell - 2 r_max (``reach``, r_max
    the largest radius; > 0 as gg_shell > d_max is required) to touch one. The region ends
    once a moving grain has moved 0.4 gg_shell (or 0.9 reach where that is less; with the
    default sizes 0.4 gg_shell = 1 < 0.9 reach = 1.17), tested every chunk
    (:func:`chunk_steps`); a fast grain (a weakly damped drop, gg_gamma << 1) can cover the
    rest of the reach within a chunk and end inside a left-out grain, which no force ever
    pushed back (the next region then starts with grains overlapping: "step 0: overlap
    ..."). So when a chunk ends with a
    grain beyond reach, the region is discarded (the deposit still holds its start), and
    simulated again from its start, the end test then every chunk / REPLAY_SPLIT steps (the
    same trajectory, ended sooner), and so on down to every step, for the rest of this drop
    (``drop_replays`` counts them). A region whose grains stay within reach is simulated
    exactly as without this test."""
    L = deposit.L
    model = cfg.drop_model()
    local = cfg.gg_scheme == "local"
    reach = cfg.gg_shell - 2.0 * float(np.max(deposit.radius[:deposit.n]))
    limit = min(0.4 * cfg.gg_shell, 0.9 * reach)   # the end test (0.4 gg_shell by default)
    chunk = piece = chunk_steps(crit, model.dt)
    own = cfg.gg_dynamics == "own"   # undamped until the switch, then gg_gamma to the end
    steps = 0
    settled = False
    t_drop = 0.0
    while not settled and t_drop < cfg.gg_max_drop_time:
        if local:
            idx, hold = deposit.region(g, cfg.gg_active_radius, cfg.gg_shell)
        else:
            idx, hold = np.arange(deposit.n), None
        sim = deposit.simulation(model, cfg.alpha, idx, hold)
        movable = sim.fixed == 0
        lg = int(np.searchsorted(idx, g))
        x_start, y_start = sim.x[lg], sim.y[lg]
        ux0, y0 = sim.unwrapped_x()[movable], sim.y[movable]

        def travel():
            """(how far g moved, the largest distance a moving grain moved) in <d>."""
            ddx = sim.x[lg] - x_start
            ddx -= L * np.rint(ddx / L)
            return (math.hypot(ddx, sim.y[lg] - y_start),
                    float(np.max(np.hypot(sim.unwrapped_x()[movable] - ux0, sim.y[movable] - y0))))

        def ended(tr=None):
            """The region's end test, on travel() (or tr, travel() of the present state)."""
            moved, spread = travel() if tr is None else tr
            return moved > 0.5 * cfg.gg_active_radius or spread > limit

        stats["drop_regions"] += 1
        replay = False
        own_start = own
        while True:
            try:
                status = _region_chunk(sim, 0.0 if own else cfg.gg_gamma, crit, chunk, piece,
                                       ended if local else lambda: False)
            except SimulationError as err:
                raise RunawayDrop.test(sim, err) from err
            own = _switched(sim, cfg, own)
            tr = travel() if local else None   # one measure of the state for both tests
            if local and tr[1] >= reach:
                replay = True
                break
            if status == "static":
                settled = True
                break
            if local and ended(tr):
                break
            if t_drop + sim.time > cfg.gg_max_drop_time:
                break
        if replay:
            if piece == 1:
                raise SimulationError(
                    f"GG drop of grain {g}: a grain of its region moved {travel()[1]:.3g} <d> "
                    f"in one step, beyond the {reach:.3g} <d> that keeps the region valid")
            piece = max(1, piece // REPLAY_SPLIT)
            stats["drop_replays"] += 1
            own = own_start
            continue
        t_drop += sim.time
        steps += sim.step
        deposit.write_back(sim, idx)
    return settled, t_drop, steps


def prepare_gg(cfg: PrepareConfig, rng, ckpt=None):
    """The GG layer: (Simulation, outcome, info, drop positions as Layer variables
    ``gg_drop_x``, ``gg_drop_y``) (see :mod:`.protocols`). Checkpoint stage ``gg_drops``
    every gg_checkpoint_every drops."""
    L, (xs, ys, rs, ms), d = substrate_and_sizes(cfg, rng)
    mass = grain_masses(cfg, d)
    xdrop = rng.uniform(0.0, L, cfg.n_grains)
    deposit = Deposit(xs, ys, rs, ms, np.ones(len(xs)), L, capacity=cfg.n_grains)
    crit = drop_criterion(cfg)
    watch = FlowWatch(cfg)   # watches the final settle; its wall clock starts with the drops
    stats = {"drop_steps": [], **{k: 0 for k in COUNTERS}}
    relax = {k: [] for k in RELAX_RECORDS}   # the whole-deposit relaxations (RELAX_RECORDS)
    recording = cfg.flow_detect != "off"
    drops = []
    last = _time.monotonic()
    t_sim = 0.0
    k_start = 0
    global_every = max(1, round(cfg.gg_global_rows * L / float(np.mean(d)))) if cfg.gg_global_rows > 0 else 0
    got = ckpt.load_arrays("gg_drops") if ckpt else None
    if got:
        arr, saved = got
        deposit.restore(arr)
        drops = [tuple(p) for p in arr["drops"]]
        stats = {"drop_steps": list(arr["drop_steps"]), **{k: saved.get(k, 0) for k in COUNTERS}}
        relax = {k: list(np.atleast_1d(arr[f"relax_{k}"])) if f"relax_{k}" in arr else []
                 for k in RELAX_RECORDS}
        t_sim, k_start = saved["t_sim"], saved["k"] + 1
    runaway_info = {}
    for k in range(k_start, cfg.n_grains):
        rn = 0.5 * d[k]
        n = deposit.n
        yn = drop_height(xdrop[k], rn, deposit.x[:n], deposit.y[:n], deposit.radius[:n], L) + cfg.gg_gap
        g = deposit.add(xdrop[k], yn, rn, mass[k])
        drops.append((xdrop[k], yn))
        try:
            settled, t_drop, steps = _relax_drop(deposit, g, cfg, crit, stats)
            if (cfg.gg_scheme == "local" and global_every and (k + 1) % global_every == 0
                    and k + 1 < cfg.n_grains):
                samples = [] if recording else None
                t_glob, st_glob, wall_glob, settled_glob = relax_whole(deposit, cfg, crit, samples)
                if recording:
                    i = len(relax["drop"])
                    relax["drop"].append(k)
                    relax["time"].append(t_glob)
                    relax["settled"].append(int(settled_glob))
                    for t_s, ke_s, vx_s in samples:
                        relax["i"].append(i)
                        relax["t"].append(t_s)
                        relax["ke"].append(ke_s)
                        relax["vx"].append(vx_s)
                t_drop += t_glob
                stats["global_relaxations"] += 1
                stats["global_steps"] += st_glob
                stats["global_wall"] += wall_glob
        except RunawayDrop as run:   # the deposit flows (module docstring)
            runaway_info = dict(run.info, runaway_drop=k,
                                runaway_time=t_sim + run.info["runaway_time"])
            break
        t_sim += t_drop
        if not settled:
            stats["drop_unsettled"] += 1
        stats["drop_steps"].append(steps)
        if ckpt and (k + 1) % cfg.gg_checkpoint_every == 0 and k + 1 < cfg.n_grains:
            arr = deposit.arrays()
            arr.update(drops=np.asarray(drops), drop_steps=np.asarray(stats["drop_steps"], np.int64))
            arr.update({f"relax_{q}": np.asarray(v, RELAX_RECORDS[q][0]) for q, v in relax.items()})
            ckpt.save_arrays("gg_drops", arr, {"k": k, "t_sim": t_sim,
                                               **{q: stats[q] for q in COUNTERS}})
        if _time.monotonic() - last > 5.0:
            log.info("GG: %d / %d grains dropped, simulated time %.1f", k + 1, cfg.n_grains, t_sim)
            last = _time.monotonic()
    sim = deposit.simulation(cfg.model(), cfg.alpha)
    ds = np.asarray(stats["drop_steps"], float)
    info = {"drop_sim_time": t_sim, "drop_steps_mean": float(ds.mean()) if ds.size else math.nan,
            "drop_steps_max": float(ds.max()) if ds.size else math.nan,
            "drop_regions": stats["drop_regions"], "drops_unsettled": stats["drop_unsettled"],
            "drop_replays": stats["drop_replays"],
            "global_relaxations": stats["global_relaxations"], "global_steps": stats["global_steps"],
            "global_wall": stats["global_wall"]}
    if runaway_info:   # flowing during the drops: the deposit as it stood, no final settle
        info.update(runaway_info)
        outcome = "flowing"
    else:
        try:
            outcome = settle(sim, cfg, cfg.max_time, "GG final", info, watch=watch)
        except SimulationError as err:
            outcome = runaway(sim, err, info)
    info["t_settle"] = sim.time
    drops = np.asarray(drops)
    layer_vars = {
        "gg_drop_x": ("drop", drops[:, 0], attrs("length", "x of each GG drop, in order")),
        "gg_drop_y": ("drop", drops[:, 1], attrs("length", "y of each GG drop, in order")),
    }
    if recording:
        for q, (dtype, dim, unit, what) in RELAX_RECORDS.items():
            layer_vars[f"gg_relax_{q}"] = (dim, np.asarray(relax[q], dtype), attrs(unit, what))
    watch.record(info, layer_vars)
    return sim, outcome, info, layer_vars
