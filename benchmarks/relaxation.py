"""Steps to static equilibrium with contact damping alone vs with the global relaxation damping.

    .venv/bin/python benchmarks/relaxation.py [--n 900] [--seeds 0 1 2] [--max-time T]

For each seed: an N-grain layer rained at alpha = 0 (grains at rest on a lattice of pitch
1.25 <d> above the rough substrate, period L = round(sqrt(N pi/4 * 1.0133/0.82 * 6)), as in
benchmarks/dem_throughput.py) falls with contact damping only, for the free-fall time of
its top row. From that one state, two continuations run until the default static criterion
(incline.config: every mobile grain's |F| < 1e-4 m g and |T| < 1e-4 m g R, KE per grain
< 1e-8 <m> g <d>, held for 1 sqrt(<d>/g)):

* ``contact``: contact damping alone (gamma = 0);
* ``global@fall``: the global viscous damping gamma = engine.GAMMA_RELAX switched on at once;
* ``global@1e-3``, ``global@1e-4``, ``global@1e-5``: contact damping alone until the kinetic
  energy per grain first falls below 1e-3 (the prepare protocols' default ``ke_switch``),
  1e-4 or 1e-5 <m> g <d>, then gamma = GAMMA_RELAX. Below some threshold the rain's
  rearrangements are over and what is left is the slowly decaying collective "breathing"
  mode: from there on the global damping should change the path, not the state reached.

Printed per run: steps after the fall to the criterion, the steps at which KE per grain
first fell below 1e-4 and 1e-5, and the final static state's statistics in the bulk (grains
whose centres lie more than 2 <d> above the substrate top and below the free surface):
packing fraction phi (exact disc areas in the band), mean coordination Z of bulk grains
(contacts with f_n > 0), and the mean friction mobilisation |f_t| / (mu f_n) over all
contacts. The last lines compare the two protocols' means over seeds with their
seed-to-seed scatter.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from dem_throughput import period_for, rained  # noqa: E402

from incline.dem.engine import GAMMA_RELAX, StaticCriterion  # noqa: E402
from incline.layer import surface_and_base  # noqa: E402

BAND = 2.0  # <d> left out at the bottom and at the top of the layer


def disc_area_below(t, r):
    """Area of a disc of radius r (centre at 0) below the line y = t."""
    u = np.clip(t / r, -1.0, 1.0)
    return r * r * (math.pi - np.arccos(u)) + t * np.sqrt(np.maximum(r * r - t * t, 0.0))


def statistics(sim) -> dict:
    ys, yb = surface_and_base(sim.x, sim.y, sim.radius, sim.fixed, sim.L)
    lo, hi = yb + BAND, ys - BAND
    mob = sim.fixed == 0
    r, y = sim.radius[mob], sim.y[mob]
    area = disc_area_below(hi - y, r) - disc_area_below(lo - y, r)
    phi = float(area.sum() / (sim.L * (hi - lo)))
    c = sim.contacts()
    on = c["fn"] > 0
    z = np.zeros(sim.n)
    np.add.at(z, c["i"][on], 1)
    np.add.at(z, c["j"][on], 1)
    bulk = mob & (sim.y > lo) & (sim.y < hi)
    mobil = np.abs(c["ft"][on]) / (sim.model.mu * c["fn"][on])
    return dict(phi=phi, Z=float(z[bulk].mean()), mobilisation=float(mobil.mean()),
                sliding=float(np.mean(mobil > 1 - 1e-9)), h=ys - yb)


def ke_per_grain(sim) -> float:
    return sim.kinetic_energy() / max(1, int((sim.fixed == 0).sum()))


def relax(sim, switch_ke, max_time: float) -> dict:
    """Relax to the static criterion; global damping from when KE/grain < switch_ke
    (None: never; 0: at once)."""
    crit = StaticCriterion()
    start = sim.step
    marks = {1e-4: None, 1e-5: None}

    def watch(s):
        for k in marks:
            if marks[k] is None and ke_per_grain(s) < k:
                marks[k] = s.step - start

    t0 = time.perf_counter()
    t_end = sim.time + max_time
    gamma = 0.0 if switch_ke is None else GAMMA_RELAX
    if switch_ke:  # contact damping alone until the rain's motion has died out
        while ke_per_grain(sim) >= switch_ke and sim.time < t_end:
            sim.run(500)
            watch(sim)
    switched = sim.step - start
    out = sim.run_to_static(t_end - sim.time, gamma=gamma, criterion=crit, chunk=500, on_chunk=watch)
    watch(sim)
    return dict(outcome=out, steps=sim.step - start, switched=switched, ke1e4=marks[1e-4],
                ke1e5=marks[1e-5], wall=time.perf_counter() - t0, **statistics(sim))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=900)
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--max-time", type=float, default=1500.0,
                   help="time limit of each relaxation, sqrt(<d>/g)")
    a = p.parse_args(argv)
    L = period_for(a.n)
    variants = {"contact": None, "global@fall": 0.0, "global@1e-3": 1e-3, "global@1e-4": 1e-4, "global@1e-5": 1e-5}
    res = {k: [] for k in variants}
    for seed in a.seeds:
        base = rained(a.n, L, seed)
        top = 2.5 + (a.n // int(L / 1.25)) * 1.25
        fall = int(round(math.sqrt(2 * top) / base.dt))
        base.run(fall)
        for name, switch in variants.items():
            sim = base.subset(np.ones(base.n, bool))
            r = relax(sim, switch, a.max_time)
            res[name].append(r)
            on = "never" if switch is None else f"from step {r['switched']}"
            print(f"seed {seed} {name:>11} (gamma on {on}): {r['outcome']} after {r['steps']} steps "
                  f"(+{fall} of fall); KE/grain < 1e-4 at {r['ke1e4']}, < 1e-5 at {r['ke1e5']}; "
                  f"phi {r['phi']:.4f}  Z {r['Z']:.3f}  <|ft|/mu fn> {r['mobilisation']:.4f}  "
                  f"sliding {r['sliding']:.4f}  h {r['h']:.2f}  [{r['wall']:.0f} s]", flush=True)
    print(f"# N = {a.n}, L = {L:g}, seeds {a.seeds}: mean +- std over seeds; for each global "
          "variant also its paired difference from contact (same seed, same rained state): "
          "mean +- std over seeds")
    nse = len(a.seeds)
    sd = lambda v: float(np.std(v, ddof=1)) if nse > 1 else 0.0
    for key in ("steps", "phi", "Z", "mobilisation", "sliding"):
        c = np.array([r[key] for r in res["contact"]], float)
        row = f"{key:>13}: contact {c.mean():.5g} +- {sd(c):.2g}"
        for name in list(variants)[1:]:
            g = np.array([r[key] for r in res[name]], float)
            row += f" | {name} {g.mean():.5g} +- {sd(g):.2g} (diff {np.mean(g - c):+.2g} +- {sd(g - c):.1g})"
        print(row)
    c_steps = np.mean([r["steps"] for r in res["contact"]])
    for name in list(variants)[1:]:
        print(f"steps_saved_factor[{name}]={c_steps / np.mean([r['steps'] for r in res[name]]):.2f}")


if __name__ == "__main__":
    main()
