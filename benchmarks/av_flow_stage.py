"""The AV flow stage at a given av_flow_alpha: is it a steady flow, and how violent is it?

    python benchmarks/av_flow_stage.py OUT.jsonl N FLOW_ALPHAS SEEDS

For each (av_flow_alpha, seed) (comma-separated lists; one thread, one at a time) the flow
stage of the AV protocol (``incline.prepare.avalanche.av_flow``, the preparation's own code)
is run as the preparation runs it, and every chunk of 2000 steps records: the time, the
kinetic energy per grain (<m> g <d>), the mean downhill velocity and the largest speed of
the mobile grains (sqrt(g <d>)), the largest overlap of a contact over the smaller radius
(at that step), and the highest grain centre above the base (<d>). One JSON line per run is
appended to OUT.jsonl (a rerun skips the runs already there): outcome ``steady`` (the
stage's end test met: steady within av_steady_tol and av_flow_lengths travelled),
``crash`` (the engine stopped it: an overlap above half a radius, the message kept),
``not_steady`` (av_max_flow_time passed), the stage's time and wall seconds, and the
samples. The last line per run summarises: the largest speed and overlap over the stage.

Why: at N = 3600 an AV layer's flow stage at the default av_flow_alpha = 20 deg stopped
on an overlap above half a radius (seed 3; docs/prepare.md), as at 22 deg before.
"""
from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import numba
import numpy as np

from incline.dem.engine import SimulationError
from incline.prepare import PrepareConfig
from incline.prepare.avalanche import av_flow


def _watch(samples):
    def on_chunk(sim):
        mob = sim.fixed == 0
        speed = np.hypot(sim.vx[mob], sim.vy[mob])
        c = sim.contacts()
        rmin = np.minimum(sim.radius[c["i"]], sim.radius[c["j"]])
        over = float(np.max(c["delta"] / rmin)) if c["delta"].size else 0.0
        samples.append(dict(t=float(sim.time), ke=sim.kinetic_energy() / int(mob.sum()),
                            vx=float(np.mean(sim.vx[mob])), vmax=float(speed.max()),
                            overlap=over, ytop=float(np.max(sim.y[mob]))))
    return on_chunk


def run(out: Path, n: int, alphas, seeds):
    numba.set_num_threads(1)
    done = set()
    if out.exists():
        for line in out.read_text().splitlines():
            r = json.loads(line)
            done.add((r["n"], r["av_flow_alpha"], r["seed"]))
    for seed in seeds:
        for a in alphas:
            if (n, a, seed) in done:
                continue
            cfg = PrepareConfig(prep="AV", alpha=0.0, n_grains=n, seed=seed, av_flow_alpha=a)
            cfg.validate()
            samples, msg = [], ""
            t0 = time.perf_counter()
            try:
                _, info, _ = av_flow(cfg, np.random.default_rng(seed), on_chunk=_watch(samples))
                outcome, t_end = "steady", float(info["flow_time"])
            except SimulationError as exc:
                outcome, msg, t_end = "crash", str(exc), samples[-1]["t"] if samples else math.nan
            except RuntimeError as exc:
                outcome, msg, t_end = "not_steady", str(exc), samples[-1]["t"]
            wall = time.perf_counter() - t0
            rec = dict(n=n, av_flow_alpha=a, seed=seed, outcome=outcome, message=msg,
                       t_end=t_end, wall=wall, samples=samples)
            with out.open("a") as f:
                f.write(json.dumps(rec) + "\n")
            late = [s for s in samples if s["t"] >= 0.5 * t_end] or samples
            print(f"AV N={n} flow_alpha={a} seed={seed}: {outcome:10s} t={t_end:7.1f} "
                  f"wall={wall:5.0f}s  max speed {max(s['vmax'] for s in samples):5.2f}  "
                  f"max overlap/R {max(s['overlap'] for s in samples):.3f}  "
                  f"KE/grain (2nd half) {np.mean([s['ke'] for s in late]):.2f}  "
                  f"top {max(s['ytop'] for s in samples):.1f} {msg[:60]}", flush=True)


def main(argv):
    if len(argv) != 4:
        print(__doc__)
        sys.exit(2)
    out, n, alphas, seeds = argv
    run(Path(out), int(n), [float(a) for a in alphas.split(",")],
        [int(s) for s in seeds.split(",")])


if __name__ == "__main__":
    main(sys.argv[1:])
