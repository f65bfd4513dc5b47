"""How a layer is arrested (issue 19): GG drops damped or under their own dynamics, and the
AV arrest modes, on paired seeds.

    python benchmarks/arrest_study.py layers OUT.jsonl VARIANT PREP N ALPHAS SEEDS MAX_TIME [key=value ...]
    python benchmarks/arrest_study.py scan OUT.jsonl VARIANT PREP N BRACKET SEEDS MAX_TIME RES [key=value ...]
    python benchmarks/arrest_study.py table OUT.jsonl

``layers``: one layer per angle and seed; ``scan``: the adaptive alpha_c scan of the workflow
(incline.prepare.alpha_c.scan_round: round 0 at BRACKET, widened then bisected to RES degrees on
a 0.25-degree grid); key=value: PrepareConfig fields of the variant (e.g. av_arrest=until_static,
gg_dynamics=own). Every layer is one JSON line (resumable: a line already there is not rerun):
outcome, h, phi_bulk, Z_bulk, the fractions of bulk contacts within 5 % and 1 % of the Coulomb
limit (|ft| >= 0.95 / 0.99 mu fn, contacts between mobile grains both in the bulk band of
incline.prepare.measure), settling figures, wall seconds. AV: the flow stage is run once per seed
(it depends neither on alpha nor on the arrest; saved in OUT's folder, av_flows/) and each
layer starts from its saved state.
Run with NUMBA_NUM_THREADS=1.
"""
from __future__ import annotations

import json
import sys
import warnings
import time
from pathlib import Path

import numpy as np

from incline.dem.state import load_state, save_state
from incline.layer import surface_and_base
from incline.prepare import avalanche, grain_by_grain, rain
from incline.prepare.alpha_c import scan_round
from incline.prepare.measure import BULK_BOTTOM, BULK_TOP, layer_measures
from incline.prepare.settings import PrepareConfig


def _opts(pairs):
    out = {}
    for p in pairs:
        k, v = p.split("=", 1)
        typ = type(getattr(PrepareConfig, k))
        out[k] = typ(v)
    return out


def mobilised(sim, mu):
    """Fractions of bulk contacts with |ft| >= (1 - eps) mu fn for eps = 0.05, 0.01."""
    c = sim.contacts()
    fixed = sim.fixed.astype(bool)
    ys, yb = surface_and_base(sim.x, sim.y, sim.radius, fixed, sim.L)
    inb = ~fixed & (sim.y > yb + BULK_BOTTOM) & (sim.y < ys - BULK_TOP)
    keep = inb[c["i"]] & inb[c["j"]] & (c["fn"] > 0)
    m = np.abs(c["ft"][keep]) / (mu * c["fn"][keep])
    return float(np.mean(m >= 0.95)), float(np.mean(m >= 0.99)), int(keep.sum())


class Runner:
    def __init__(self, out, variant, prep, n, max_time, opts):
        self.out, self.variant, self.prep, self.n = Path(out), variant, prep, n
        self.max_time, self.opts = max_time, opts
        self.done = {}
        if self.out.exists():
            for line in self.out.read_text().splitlines():
                r = json.loads(line)
                self.done[(r["variant"], r["prep"], r["n"], r["alpha"], r["seed"], r["max_time"])] = r

    def layer(self, alpha, seed):
        key = (self.variant, self.prep, self.n, alpha, seed, self.max_time)
        if key in self.done:
            return self.done[key]
        cfg = PrepareConfig(prep=self.prep, alpha=alpha, n_grains=self.n, seed=seed,
                            max_time=self.max_time, **self.opts)
        cfg.validate()
        t0 = time.perf_counter()
        if self.prep == "AV":   # the flow stage, saved once per N and seed next to OUT
            flows = self.out.parent / "av_flows"
            flows.mkdir(exist_ok=True)
            path = flows / f"n{self.n}_seed{seed}.nc"
            if not path.exists():
                sim, info0, x0 = avalanche.av_flow(cfg, np.random.default_rng(seed))
                save_state(sim, path.with_suffix(".tmp.nc"))
                np.save(path.with_suffix(".x0.npy"), x0)
                path.with_suffix(".json").write_text(json.dumps(
                    dict(info0, wall_flow=time.perf_counter() - t0)))
                path.with_suffix(".tmp.nc").rename(path)
                t0 = time.perf_counter()
            info0 = json.loads(path.with_suffix(".json").read_text())
            wall_flow = info0.pop("wall_flow")
            x0 = np.load(path.with_suffix(".x0.npy"))
            sim, outcome, info, _ = avalanche.tilt_and_settle(load_state(path), cfg, info0, x0)
        else:
            proto = rain.prepare_rl if self.prep == "RL" else grain_by_grain.prepare_gg
            sim, outcome, info, _ = proto(cfg, np.random.default_rng(seed))
            wall_flow = 0.0
        wall = time.perf_counter() - t0
        c = sim.contacts()
        meas = layer_measures(sim.x, sim.y, sim.radius, sim.fixed, sim.L, c["i"], c["j"])
        f5, f1, nc = mobilised(sim, cfg.mu)
        rec = dict(variant=self.variant, prep=self.prep, n=self.n, alpha=alpha, seed=seed,
                   max_time=self.max_time, opts=self.opts, outcome=outcome, h=meas["h"],
                   phi_bulk=meas["phi_bulk"], Z_bulk=meas["Z_bulk"], f5=f5, f1=f1, n_bulk_contacts=nc,
                   wall=wall, wall_flow=wall_flow,
                   **{k: float(v) for k, v in info.items() if np.isscalar(v)})
        with self.out.open("a") as f:
            f.write(json.dumps(rec) + "\n")
        print(f"{self.variant} {self.prep} N={self.n} alpha={alpha:g} seed={seed}: {outcome:8s} "
              f"phi {meas['phi_bulk']:.4f} Z {meas['Z_bulk']:.3f} f5 {f5:.3f} f1 {f1:.3f} "
              f"t_settle {info.get('t_settle', float('nan')):.1f} wall {wall:.0f}s", flush=True)
        self.done[key] = rec
        return rec

def main(argv):
    warnings.simplefilter("ignore", RuntimeWarning)   # means of no layer: NaN
    cmd, out = argv[0], argv[1]
    if cmd == "table":
        return table(out)
    variant, prep, n = argv[2], argv[3], int(argv[4])
    if cmd == "layers":
        alphas = [float(a) for a in argv[5].split(",")]
        seeds = [int(s) for s in argv[6].split(",")]
        run = Runner(out, variant, prep, n, float(argv[7]), _opts(argv[8:]))
        for seed in seeds:
            for alpha in alphas:
                run.layer(alpha, seed)
    elif cmd == "scan":
        bracket = [float(a) for a in argv[5].split(",")]
        seeds = [int(s) for s in argv[6].split(",")]
        run = Runner(out, variant, prep, n, float(argv[7]), _opts(argv[9:]))
        res = float(argv[8])
        state, angles, k = None, bracket, 0
        while angles:
            rows = [(a, s, run.layer(a, s)["outcome"]) for s in seeds for a in angles]
            state = scan_round(state, rows, prep=prep, round_index=k, resolution=res, grid=0.25)
            print(f"{variant}: round {k} {state['status']} counts {state['counts']} "
                  f"alpha_c {state['alpha_c']} next {state['next']}", flush=True)
            angles, k = state["next"], k + 1
    return 0


def table(out):
    rows = [json.loads(line) for line in Path(out).read_text().splitlines()]
    groups = {}
    for r in rows:
        groups.setdefault((r["variant"], r["prep"], r["n"], r["alpha"]), []).append(r)
    print("| variant | prep | N | alpha | layers | static | phi_bulk | Z_bulk | f(>=0.95) | f(>=0.99) | t_settle | wall |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for (v, p, n, a), rs in sorted(groups.items()):
        st = [r for r in rs if r["outcome"] == "static"]
        mean = lambda q: np.mean([r[q] for r in st]) if st else float("nan")
        print(f"| {v} | {p} | {n} | {a:g} | {len(rs)} (seeds {','.join(str(r['seed']) for r in rs)}) "
              f"| {len(st)} | {mean('phi_bulk'):.4f} | {mean('Z_bulk'):.3f} | {mean('f5'):.3f} | "
              f"{mean('f1'):.3f} | {np.mean([r.get('t_settle', np.nan) for r in rs]):.0f} | "
              f"{np.mean([r['wall'] for r in rs]):.0f} s |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
