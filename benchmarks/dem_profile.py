"""Where a DEM step goes: the kernels of one step timed one by one, one thread.

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/dem_profile.py [--cache DIR] [--steps S]

On the static N = 3600 layer of benchmarks/dem_throughput.py (cached in DIR): the whole
step (``Simulation.run``), then each kernel called S times on the same state: the fused pair
force kernel, the first kick and drift, the final kick, and the static-criterion measure
(called every check_every = 50 steps in a run with a criterion). CPU time of this process
per call, in microseconds, and per particle-step in ns.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from incline.dem import _kernels as K


def cpu_per_call(f, steps):
    f()
    c0 = time.process_time()
    for _ in range(steps):
        f()
    return (time.process_time() - c0) / steps


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--cache", default=str(Path(__file__).resolve().parents[1] / "results" / "benchmarks"))
    p.add_argument("--steps", type=int, default=2000)
    a = p.parse_args()
    import dem_throughput as T
    sim, _ = T.settled_layer(3600, seed=0, cache=Path(a.cache))
    n = sim.n
    m = sim.model
    gx, gy = sim.gravity
    bad = -np.ones(1, np.int64)
    flags = np.zeros(3, np.int64)
    rows = []
    rows.append(("whole step (Simulation.run)", cpu_per_call(lambda: sim.run(1), a.steps)))
    rows.append(("whole step, runs of 100", cpu_per_call(lambda: sim.run(100), a.steps // 100) / 100))
    rows.append(("pair forces + sums (fused)", cpu_per_call(lambda: K.pair_forces_scatter(
        sim.x, sim.y, sim.vx, sim.vy, sim.w, sim.radius, sim.mass, sim.pi, sim.pj, sim.xi, sim.eta,
        sim.pft, sim.pfn, m.kn, m.kt, m.mu, sim.dt, sim.L, False, sim.max_overlap_frac, bad, gx, gy,
        sim.extfx, sim.extfy, sim.fx, sim.fy, sim.tq, *sim._rolling_args()),
        a.steps)))
    im, ii, rt = 1 / sim.mass, 1 / sim.inertia, np.zeros(0)

    def grain_pass(total, final, drift):
        return lambda: K.grain_pass_serial(
            sim.x, sim.y, sim.vx, sim.vy, sim.w, sim.fx, sim.fy, sim.tq, rt, None, sim.radius,
            sim.mass, im, ii, sim.fixed, sim.img, sim.xb, sim.yb, gx, gy, sim.extfx, sim.extfy,
            0.0, sim.L, 0.0, sim.y_lo, sim.y_hi, sim.skin, flags, total, final, drift)
    rows.append(("kick + drift", cpu_per_call(grain_pass(None, None, True), a.steps)))
    rows.append(("final kick", cpu_per_call(grain_pass(None, True, None), a.steps)))
    rows.append(("static-criterion measure", cpu_per_call(lambda: K.equilibrium_measures(
        sim.fx, sim.fy, sim.tq, sim.vx, sim.vy, sim.w, sim.mass, sim.inertia, sim.radius, sim.fixed,
        1.0), a.steps)))
    print(f"# N = {n} atoms, {sim.pi.shape[0]} pairs, {len(sim.contacts()['i'])} contacts, one thread")
    for name, s in rows:
        print(f"{name:>32}: {1e6 * s:8.1f} us  {1e9 * s / n:7.1f} ns/particle-step")


if __name__ == "__main__":
    main()
