"""Throughput of the DEM engine (particle-steps per second) against LAMMPS, and its scaling.

    .venv/bin/python benchmarks/dem_throughput.py [--quick] [--cache DIR]

1. The layer: N = 3600 grains rained (as tests/dem_helpers.rain_layer: grains at rest on a
   lattice of pitch 1.25 <d> above the rough substrate) over a period
   L = round(sqrt(N pi/4 * 1.0133/0.82 * 6)) (the paper's h/L ~ 1/6 at packing fraction 0.82),
   settled at alpha = 0 with contact damping during the fall, then ``run_to_static`` with the
   global damping gamma = 2. Cached in DIR (default results/benchmarks/).
2. Our engine on 1 and on 2 threads (a subprocess each, NUMBA_NUM_THREADS = 1 or 2), and
   LAMMPS (``gran/hooke/history``, same kn, kt, mu, dt, skin; one core: OMP_NUM_THREADS=1,
   no MPI) on the same layer handed over through ``incline.dem.export``. Each worker: a
   warm-up run, then two timed runs of the same number of steps; the three workers run in
   turn, for three rounds; each figure is the best run (wall time; for the one-core runs
   the per-process CPU time is printed too: on a machine shared with other jobs it stays
   close to the idle-machine wall time while wall time does not). Particle-steps count
   every atom, substrate included (LAMMPS's "atom-steps").
3. Cost per step at N = 900 (its own rained, settled layer), 3600, 14400 and 57600 (the
   3600-grain layer tiled 4 and 16 times along x, with its tangential springs: exactly as
   static as the original), one thread.

The last line reads ``ratio_vs_lammps_1core=<our 1-thread throughput / LAMMPS's>``.
Targets (issue 2): ratio >= 2, speed-up >= 1.6 on 2 cores, cost per particle-step constant
within 25 % from N = 900 to 57600.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PHI_RAIN = 0.82


def period_for(n: int) -> float:
    return float(round(math.sqrt(n * math.pi / 4 * 1.0133 / PHI_RAIN * 6)))


def rained(n: int, L: float, seed: int, alpha: float = 0.0):
    """Grains at rest on a lattice of pitch 1.25 above the rough substrate (the tests' helper)."""
    if str(ROOT / "tests") not in sys.path:
        sys.path.insert(0, str(ROOT / "tests"))
    from dem_helpers import rain_layer
    return rain_layer(n=n, L=L, seed=seed, alpha=alpha)


def settled_layer(n: int, seed: int, cache: Path):
    """The settled layer of n grains (cached state file), and whether it was built now."""
    from incline.dem.state import load_state, save_state
    path = cache / f"static_n{n}_seed{seed}.nc"
    if path.is_file():
        return load_state(path), path
    L = period_for(n)
    sim = rained(n, L, seed)
    t0 = time.perf_counter()
    sim.run(int(round(math.sqrt(2 * (2.5 + n / int(L / 1.25) * 1.25)) / sim.dt)))  # the fall
    fall = sim.step
    out = sim.run_to_static(400.0, gamma=2.0)
    print(f"# built N={n} layer (L={L:g}): fall {fall} steps + relaxation {sim.step - fall} steps, "
          f"{out}, {time.perf_counter() - t0:.0f} s", flush=True)
    if out != "static":
        raise RuntimeError(f"the N={n} layer did not reach static equilibrium")
    save_state(sim, path, seed=seed)
    return sim, path


def tiled(sim, k: int):
    """The periodic layer repeated k times along x, springs included (still static)."""
    from incline.dem.engine import Simulation
    n = sim.n
    off = np.repeat(np.arange(k), n)
    t = Simulation(np.tile(sim.x, k) + off * sim.L, np.tile(sim.y, k), np.tile(sim.radius, k),
                   np.tile(sim.mass, k), np.tile(sim.fixed, k), k * sim.L, sim.model, sim.alpha,
                   np.tile(sim.vx, k), np.tile(sim.vy, k), np.tile(sim.w, k), sim.skin,
                   sim.y_lo, sim.y_hi, sim.max_overlap_frac)
    pi, pj, xi = sim.springs()
    s = -np.rint((sim.x[pj] - sim.x[pi]) / sim.L).astype(np.int64)  # tile of j's nearest image
    a = (pi[None, :] + np.arange(k)[:, None] * n).ravel()
    b = (pj[None, :] + ((np.arange(k)[:, None] + s[None, :]) % k) * n).ravel()
    t.set_springs(a, b, np.tile(xi, k))           # xi is unchanged when i and j swap
    return t


# ------------------------------------------------------------------------- workers
def _time_runs(run, steps: int, repeats: int = 2):
    """(best wall time, best CPU time of this process) over the repeats."""
    wall = cpu = math.inf
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        run(steps)
        wall = min(wall, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    return wall, cpu


def worker_engine(state: str, steps: int, tile: int) -> dict:
    import numba
    from incline.dem.state import load_state
    sim = load_state(state)
    if tile > 1:
        sim = tiled(sim, tile)
    sim.run(min(steps, 200))  # warm-up (compilation is cached)
    r0 = sim.n_rebuilds
    best, cpu = _time_runs(sim.run, steps)
    return dict(n=sim.n, steps=steps, seconds=best, rate=sim.n * steps / best, cpu=cpu,
                threads=numba.get_num_threads(), rebuilds=sim.n_rebuilds - r0,
                ke=sim.kinetic_energy() / max(1, int((sim.fixed == 0).sum())))


def worker_lammps(state: str, steps: int) -> dict:
    from incline.dem import export
    from incline.dem.state import load_state
    sim = load_state(state)
    with tempfile.TemporaryDirectory() as d:
        export.write_lammps(sim, d)
        lmp = export.open_lammps()
        cwd = os.getcwd()
        os.chdir(d)
        try:
            for c in export.lammps_setup(sim, export.DATA_NAME):
                lmp.command(c)
            lmp.command("thermo 0")
            lmp.command(f"run {min(steps, 200)}")
            best, cpu = _time_runs(lambda s: lmp.command(f"run {s} pre no post no"), steps)
        finally:
            os.chdir(cwd)
        n = lmp.get_natoms()
        lmp.close()
    return dict(n=n, steps=steps, seconds=best, rate=n * steps / best, cpu=cpu, threads=1)


def spawn(kind: str, state: Path, steps: int, threads: int = 1, tile: int = 1) -> dict:
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads), OMP_NUM_THREADS="1",
               PYTHONPATH=str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", ""))
    cmd = [sys.executable, __file__, "--worker", kind, "--state", str(state), "--steps", str(steps),
           "--tile", str(tile)]
    out = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    if out.returncode != 0:
        raise RuntimeError(f"{kind} worker failed:\n{out.stderr[-3000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


# ------------------------------------------------------------------------- main
def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cache", default=str(ROOT / "results" / "benchmarks"))
    p.add_argument("--quick", action="store_true", help="fewer steps (a smoke run)")
    p.add_argument("--rounds", type=int, default=3, help="interleaved rounds; the best counts")
    p.add_argument("--worker", choices=("engine", "lammps"), help=argparse.SUPPRESS)
    p.add_argument("--state", help=argparse.SUPPRESS)
    p.add_argument("--steps", type=int, default=0, help=argparse.SUPPRESS)
    p.add_argument("--tile", type=int, default=1, help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.worker == "engine":
        print(json.dumps(worker_engine(a.state, a.steps, a.tile)))
        return
    if a.worker == "lammps":
        print(json.dumps(worker_lammps(a.state, a.steps)))
        return

    cache = Path(a.cache)
    cache.mkdir(parents=True, exist_ok=True)
    work = 2e6 if a.quick else 2e7  # particle-steps per timed run
    sim3600, s3600 = settled_layer(3600, seed=0, cache=cache)
    n = sim3600.n
    steps = int(work / n)
    print(f"# static layer: {int((sim3600.fixed == 0).sum())} grains + {int(sim3600.fixed.sum())} "
          f"substrate, L = {sim3600.L:g}, dt = {sim3600.dt:.4g}, {steps} steps per timed run")
    print(f"# load average before: {' '.join(f'{v:.2f}' for v in os.getloadavg())} "
          f"on {os.cpu_count()} cores (other work on the machine slows every figure)", flush=True)
    best = {}
    for _ in range(a.rounds):  # interleaved, so that all three see the same machine load
        for key, kind, th in (("e1", "engine", 1), ("e2", "engine", 2), ("lm", "lammps", 1)):
            r = spawn(kind, s3600, steps, threads=th)
            if key not in best or r["rate"] > best[key]["rate"]:
                best[key] = dict(r, cpu=min(r["cpu"], best.get(key, r)["cpu"]))
            else:
                best[key]["cpu"] = min(r["cpu"], best[key]["cpu"])
    e1, e2, lm = best["e1"], best["e2"], best["lm"]
    for r in (e1, lm):
        r["rate_cpu"] = r["n"] * r["steps"] / r["cpu"]
    for name, r in (("incline 1 thread", e1), ("incline 2 threads", e2), ("LAMMPS 1 core", lm)):
        print(f"{name:>18}: {r['rate'] / 1e6:7.2f} M particle-steps/s  "
              f"({1e6 * r['seconds'] / r['steps']:8.1f} us/step, N = {r['n']})")
    print(f"   one core, by CPU time (insensitive to other jobs' share of the core): incline "
          f"{e1['rate_cpu'] / 1e6:.2f}, LAMMPS {lm['rate_cpu'] / 1e6:.2f} M particle-steps/s, "
          f"ratio {e1['rate_cpu'] / lm['rate_cpu']:.3f}")
    print(f"speed-up on 2 threads: {e2['rate'] / e1['rate']:.2f}  (target >= 1.6)")
    print(f"incline 2 threads vs LAMMPS 1 core: {e2['rate'] / lm['rate']:.2f}")
    print(f"incline 1 thread vs LAMMPS 1 core (wall): {e1['rate'] / lm['rate']:.3f}  (target >= 2)")
    print(f"# rebuilds during timing: 1 thread {e1['rebuilds']}, 2 threads {e2['rebuilds']}; "
          f"KE/grain {e1['ke']:.2g}")

    # cost per step against N (one thread)
    sim900, s900 = settled_layer(900, seed=0, cache=cache)
    rows = [(900, spawn("engine", s900, int(work / sim900.n), 1)), (3600, e1)]
    for k in (4, 16):
        rows.append((3600 * k, spawn("engine", s3600, max(50, int(work / (n * k))), 1, tile=k)))
    ref = e1["seconds"] / e1["steps"] / e1["n"]
    ref_cpu = e1["cpu"] / e1["steps"] / e1["n"]
    print("# cost per step, 1 thread (N = 900 own layer; 14400, 57600 = the 3600 layer tiled x4, x16);"
          " wall and CPU time")
    print(f"{'N grains':>9} {'atoms':>7} {'ms/step':>9} {'ns/particle-step':>17} {'vs N=3600':>10}"
          f" {'CPU ns/p-step':>14} {'vs N=3600':>10}")
    for N, r in rows:
        per = r["seconds"] / r["steps"]
        pc = r["cpu"] / r["steps"]
        print(f"{N:>9} {r['n']:>7} {1e3 * per:9.3f} {1e9 * per / r['n']:17.1f} "
              f"{per / r['n'] / ref:10.3f} {1e9 * pc / r['n']:14.1f} {pc / r['n'] / ref_cpu:10.3f}")
    for what, key in (("wall", "seconds"), ("CPU", "cpu")):
        spread = [r[key] / r["steps"] / r["n"] for _, r in rows]
        print(f"cost per particle-step max/min over N = 900..57600 ({what}): "
              f"{max(spread) / min(spread):.3f} (target <= 1.25)")
    print(f"# load average after: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    print(f"ratio_vs_lammps_1core={e1['rate'] / lm['rate']:.3f}")  # wall time, best of rounds


if __name__ == "__main__":
    main()
