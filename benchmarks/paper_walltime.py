"""Predicted wall time of `snakemake --cores 2 --config scale=paper` from per-job costs.

Usage: python benchmarks/paper_walltime.py [--config config.yaml] [--cores 2] [--flowing-from 0.98]
           [--alpha-c GG=23,RL=15.5,AV=15.5] [--settle GG=60,RL=150,AV=370] [--scale paper]
           [--calibrate] [--flowing-factor 1] [--direct-s 0] [--respond-near-s GG=450]

Builds the DAG of the scale's jobs (config.yaml resolved as the workflow resolves it) and
list-schedules it on ``--cores`` cores (a ready job goes to a free core, the one with the
longest path to the end first; every job one thread), then prints the predicted wall time
per rule (the sum of its jobs' costs, CPU) and in total (the schedule's makespan), and the
rounds of the alpha_c scan (each round waits for the one before).

Per-job costs: the rules' cost models (workflow/resources.yaml, incline.workflow.resources:
fitted to benchmarks at N <= 1600 on the shared 2-core machine; the incremental response's
per grain and (load, theta) measured at N = 3600) at the scale's N. A layer's
cost needs its simulated time T: a flowing layer runs to max_time (AV: plus its flow stage,
the model's envelope); a static layer stops after its settling time ``--settle`` (time
units after the protocol's start of the whole-layer dynamics; defaults from docs/prepare.md,
N = 3600: RL and AV stop 99-152 after the tilt, AV's flow stage 219, GG holds within 60).
The scan's outcomes assume a sharp transition at ``--alpha-c`` (docs/prepare.md at
N = 3600: GG ~23, RL ~15.5, AV ~15.5 deg): a layer is static below it, flowing at or above
it, and the rounds are those incline.prepare.alpha_c.next_angles draws from these outcomes.
The study's layers at fractions >= ``--flowing-from`` of alpha_c are counted flowing (the
transition's width; a worst case), the others static. Rules without a cost model
(elastic_direct, elastic_direct_aggregate) are listed and costed at ``--direct-s`` seconds a
job (0: not counted). The model's costs are also compared with the measured static layers at
N = 3600 (docs/prepare.md, one thread).
"""
from __future__ import annotations

import argparse
import heapq
import math
from collections import defaultdict
from pathlib import Path

import numpy as np
import yaml

from incline.prepare.alpha_c import next_angles
from incline.workflow import resources as R
from incline.workflow import settings
from incline.workflow.design import afmt, alphas_from_fractions, check_fractions, load_batches

ROOT = Path(__file__).resolve().parents[1]
#: measured single-thread wall times of static layers at N = 3600, alpha 0 (docs/prepare.md)
MEASURED_STATIC_3600 = {"RL": 19.2, "AV": 73.6, "GG": 134.8}
#: measured CPU seconds of one respond job at N = 3600 (incremental, 13 loads x 5 thetas, the
#: rule's command; benchmarks/response_cost.py, docs/response.md "Cost at the paper scale"):
#: the mean of the layers at alpha 10 and 14.5 (RL 4.03, 5.92; AV 4.64, 4.55) and 10 (GG 5.10),
#: seed 0. GG near its alpha_c is not in it (at 22 deg one path of the 65 took 433 s): see
#: --respond-near-s
MEASURED_RESPOND_3600 = {"RL": 4.98, "AV": 4.60, "GG": 5.10}


def pairs(text, cast=float):
    return {k: cast(v) for k, v in (kv.split("=") for kv in text.split(","))}


def resolved_scale(name, config_file):
    """The scale's parameters with the schema's defaults, as common.smk resolves them."""
    from snakemake.utils import validate

    config = yaml.safe_load(Path(config_file).read_text())
    scale = settings.angles_choice(config["scales"][name], {}, f"scales.{name}")
    resolved = {"scale": name, "scales": {name: scale}}
    validate(resolved, str(ROOT / "workflow/schemas/config.schema.yaml"))
    P = resolved["scales"][name]
    for key in ("n_grains", "aspect", "max_time"):
        if P["alpha_c"][key] is None:
            P["alpha_c"][key] = P[key]
    return P


class Dag:
    def __init__(self):
        self.cost, self.rule, self.deps = {}, {}, defaultdict(set)

    def add(self, name, rule, cost, deps=()):
        self.cost[name], self.rule[name] = float(cost), rule
        self.deps[name] |= set(deps)
        return name

    def schedule(self, cores):
        """(makespan, {job: (start, end)}): list scheduling, longest path to the end first."""
        users = defaultdict(set)
        for j, ds in self.deps.items():
            for d in ds:
                users[d].add(j)
        tail = {}

        def longest(j):
            if j not in tail:
                tail[j] = self.cost[j] + max((longest(u) for u in users[j]), default=0.0)
            return tail[j]

        import sys
        sys.setrecursionlimit(100000)
        waiting = {j: len(self.deps[j]) for j in self.cost}
        ready = [(-longest(j), j) for j, n in waiting.items() if n == 0]
        heapq.heapify(ready)
        running, now, span = [], 0.0, {}
        while ready or running:
            while ready and len(running) < cores:
                _, j = heapq.heappop(ready)
                span[j] = (now, now + self.cost[j])
                heapq.heappush(running, (now + self.cost[j], j))
            now, j = heapq.heappop(running)
            for u in users[j]:
                waiting[u] -= 1
                if waiting[u] == 0:
                    heapq.heappush(ready, (-longest(u), u))
        return now, span


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scale", default="paper")
    ap.add_argument("--config", default=str(ROOT / "config.yaml"))
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--flowing-from", type=float, default=0.98)
    ap.add_argument("--alpha-c", default="GG=23,RL=15.5,AV=15.5")
    ap.add_argument("--settle", default="GG=60,RL=150,AV=370")
    ap.add_argument("--direct-s", type=float, default=0.0)
    ap.add_argument("--calibrate", action="store_true",
                    help="divide each preparation's layer costs by the model / measured ratio "
                         "of its static layer at N = 3600 (MEASURED_STATIC_3600), and its "
                         "respond costs by that of its respond jobs (MEASURED_RESPOND_3600)")
    ap.add_argument("--static-s", default="",
                    help="PREP=S,...: with --calibrate, calibrate to these measured static layer "
                         "costs at N = 3600 (one thread, seconds) instead of "
                         "MEASURED_STATIC_3600, e.g. the engine of a later commit")
    ap.add_argument("--av-flow-s", type=float, default=0.0,
                    help="CPU seconds of one AV flow stage at the scale's N (the flow the "
                         "workflow's AV layers of one seed share, incline.prepare.flow_store): "
                         "the first AV layer of a seed pays it, the others cost that much less; "
                         "0: every layer pays its own (no store)")
    ap.add_argument("--flowing-factor", type=float, default=1.0,
                    help="a flowing layer costs this fraction of the model's run to max_time "
                         "(0.2: issue 17's target for an early flowing criterion)")
    ap.add_argument("--layer-s", default="",
                    help="PREP=STATIC/FLOWING,...: measured CPU seconds of one layer of the "
                         "scale's N (a static one, a flowing one; AV without its flow stage "
                         "where --av-flow-s is given, which it then adds to a seed's first), "
                         "used instead of the model for that preparation's scan and study "
                         "layers, e.g. the per-job costs of a paper-scale run "
                         "(benchmarks/run_costs.py); STATIC and FLOWING may each be "
                         "ALPHA:S;ALPHA:S...: measured at several tilts, interpolated linearly "
                         "in alpha (held constant beyond the first and last)")
    ap.add_argument("--respond-near-s", default="",
                    help="PREP=S,...: a respond job of a layer at >= 0.9 alpha_c costs S seconds "
                         "(e.g. GG=450: the measured GG layer at 22 deg, docs/response.md)")
    args = ap.parse_args(argv)
    P = resolved_scale(args.scale, args.config)
    measured_static = dict(MEASURED_STATIC_3600)
    measured_static.update(pairs(args.static_s) if args.static_s else {})
    true_ac, settle = pairs(args.alpha_c), pairs(args.settle)
    near_s = pairs(args.respond_near_s) if args.respond_near_s else {}
    fitted = R.load(ROOT / "workflow/resources.yaml")
    models = fitted["models"]
    pm = models["prepare"]

    def model_layer_s(prep, N, max_time, static):
        T = settle[prep] if static else max_time + (R._flow_budget(pm, N) if prep == "AV" else 0)
        return R.model_seconds(pm, {"prep": prep, "N": N, "T": T})

    calib = {p: (model_layer_s(p, 3600, P["max_time"], True) / m if args.calibrate else 1.0)
             for p, m in measured_static.items()}

    def model_respond_s(method, N, loads, thetas):
        """The respond model: the linear job's, plus the method's per grain and (load, theta)."""
        per = {"incremental": fitted.get("incremental_response_s_per_grain_load",
                                         R.INCREMENTAL_S_PER_GRAIN_LOAD),
               "dynamic": fitted.get("dynamic_response_s_per_grain_load",
                                     R.DYNAMIC_S_PER_GRAIN_LOAD)}.get(method, 0.0)
        return (R.model_seconds(models["respond"], {"N": N, "loads": loads, "thetas": thetas})
                + per * N * loads * thetas)

    calib_respond = {p: (model_respond_s("incremental", 3600, 13, 5) / m if args.calibrate else 1.0)
                     for p, m in MEASURED_RESPOND_3600.items()}

    measured_layer = {}
    for kv in filter(None, args.layer_s.split(",")):
        k, v = kv.split("=")
        measured_layer[k] = tuple(sorted(tuple(float(y) for y in p.split(":")) if ":" in p
                                         else (0.0, float(p)) for p in part.split(";"))
                                  for part in v.split("/"))

    def layer_s(prep, N, max_time, static, alpha=0.0):
        if prep in measured_layer:
            pts = measured_layer[prep][0 if static else 1]
            c = float(np.interp(float(alpha), [a for a, _ in pts], [c for _, c in pts]))
            return c + (args.av_flow_s if prep == "AV" else 0.0)
        s = model_layer_s(prep, N, max_time, static) / calib[prep]
        return s if static else s * args.flowing_factor

    def files_s(rule, files):
        return R.model_seconds(models[rule], {"files": files})

    N, scan = int(P["n_grains"]), P["alpha_c"]
    seeds, sseeds = P["seeds"], scan["seeds"]
    dag = Dag()
    flowed = set()

    def shared_flow(prep, n, seed, cost):
        """An AV layer's cost with the flow store: the first of (N, seed) computes the flow
        (the scan's layers come first in the DAG), the others read it."""
        if prep != "AV" or args.av_flow_s <= 0:
            return cost
        if (n, seed) in flowed:
            return max(cost - args.av_flow_s, 0.0)
        flowed.add((n, seed))
        return cost
    # the scan, round by round
    scan_alphas = scan["alphas"]
    last_round, rounds_of, ac_scan = {}, {}, {}
    for prep in scan["preps"]:
        angles = list(scan_alphas[prep] if isinstance(scan_alphas, dict) else scan_alphas)
        counts, prev, k, per_round = {}, None, 0, []
        while True:
            jobs = []
            for a in angles:
                static = a < true_ac[prep]
                counts[float(a)] = (len(sseeds) * static, len(sseeds))
                for s in sseeds:
                    n_scan = int(scan["n_grains"])
                    jobs.append(dag.add(f"scan {prep} {afmt(a)} {s}", "prepare_scan",
                                        shared_flow(prep, n_scan, s,
                                                    layer_s(prep, n_scan, scan["max_time"], static, a)),
                                        [prev] if prev else []))
            nxt, status, _ = next_angles(counts, resolution=scan["resolution"], grid=scan["grid"],
                                         round_index=k, max_rounds=scan["max_rounds"])
            prev = dag.add(f"round {prep} {k}", "alpha_c_round",
                           files_s("alpha_c", len(jobs)), jobs)
            per_round.append(angles)
            if not nxt:
                break
            angles, k = nxt, k + 1
        rounds_of[prep] = (per_round, status)
        last_round[prep] = prev
        f = {a: n_s / n for a, (n_s, n) in sorted(counts.items())}
        from incline.prepare.alpha_c import critical_angle
        ac_scan[prep] = float(critical_angle(np.array(list(f)), np.array(list(f.values())))[0])
        dag.add(f"alpha_c {prep}", "alpha_c", files_s("alpha_c", len(counts) * len(sseeds)), [prev])
    # the study's angles
    if P["alpha_fractions"] is not None:
        fr = check_fractions(P["alpha_fractions"], P["preps"])
        alphas = {p: alphas_from_fractions(ac_scan[p], fr[p], P["alpha_grid"]) for p in P["preps"]}
        frac_of = {p: {a: float(a) / ac_scan[p] for a in alphas[p]} for p in P["preps"]}
    else:
        from incline.workflow.design import alphas_by_prep
        alphas = alphas_by_prep(P["alphas"], P["preps"])
        frac_of = {p: {a: float(a) / true_ac[p] for a in alphas[p]} for p in P["preps"]}
    # study layers, then the per-layer and per-pair rules
    _, batches = load_batches(int(P["n_loads"]), P["load_batch"])
    loads = int(P["n_loads"]) / len(batches)
    thetas = len(P["thetas"])
    respond_s = {p: model_respond_s(P["method"], N, loads, thetas) / calib_respond[p]
                 for p in P["preps"]}
    layers, static_layers, fanin = [], defaultdict(list), []
    for p in P["preps"]:
        gate = [last_round[p]] if P["alpha_fractions"] is not None else []
        for a in alphas[p]:
            static = frac_of[p].get(a, 0.0) < args.flowing_from and float(a) < true_ac[p]
            for s in seeds:
                j = dag.add(f"prepare {p} {a} {s}", "prepare",
                            shared_flow(p, N, s, layer_s(p, N, P["max_time"], static, a)), gate)
                layers.append(j)
                if static:
                    static_layers[(p, a)].append(j)
    outcomes = dag.add("outcomes", "outcomes", files_s("outcomes", len(layers)), layers)
    for (p, a), js in static_layers.items():
        cost = near_s.get(p, respond_s[p]) if frac_of[p].get(a, 0.0) >= 0.9 else respond_s[p]
        resp = [dag.add(f"respond {j} {b}", "respond", cost, [outcomes])
                for j in js for b in batches]
        prof = dag.add(f"profiles {p} {a}", "profiles", files_s("profiles", len(resp)), resp)
        fanin.append(dag.add(f"fit {p} {a}", "fit", R.model_seconds(models["fit"], {}), [prof]))
        direct = [dag.add(f"elastic_direct {j}", "elastic_direct", args.direct_s, [outcomes]) for j in js]
        fanin.append(dag.add(f"elastic_direct_aggregate {p} {a}", "elastic_direct_aggregate",
                             args.direct_s, direct))
    for p in P["preps"]:
        for a in alphas[p]:
            mic = [dag.add(f"micro {j}", "micro", R.model_seconds(models["micro"], {"N": N}), [j])
                   for j in layers if j.startswith(f"prepare {p} {a} ")]
            fanin.append(dag.add(f"micro_aggregate {p} {a}", "micro_aggregate",
                                 files_s("micro_aggregate", len(mic)), mic))
    n_pairs = sum(len(v) for v in alphas.values())
    collect = dag.add("collect", "collect", files_s("collect", 3 * n_pairs + 8),
                      fanin + [outcomes] + [f"alpha_c {p}" for p in scan["preps"]])
    for rule in ("figures", "table1"):
        dag.add(rule, rule, R.model_seconds(models[rule], {}), [collect])

    makespan, span = dag.schedule(args.cores)
    print(f"scale={args.scale}: N = {N}, {len(seeds)} seeds, method {P['method']}, "
          f"{int(P['n_loads'])} loads x {thetas} thetas per layer; {args.cores} cores")
    print(f"assumed: sharp transition at alpha_c {true_ac}; static layers settle after {settle} "
          f"time units; study layers at >= {args.flowing_from} alpha_c flowing; flowing layers at "
          f"{args.flowing_factor} x the run to max_time; "
          + (f"AV flow stages shared per seed ({args.av_flow_s:g} s each); " if args.av_flow_s > 0 else "")
          + ("layer and respond costs calibrated to the measured jobs at N = 3600" if args.calibrate
             else "layer and respond costs from the model, uncalibrated")
          + (f"; measured layer costs (static/flowing, s) {measured_layer}" if measured_layer else ""))
    print("\nthe model against measured static layers at N = 3600, alpha 0, one thread:")
    for p, meas in measured_static.items():
        pred = model_layer_s(p, 3600, P["max_time"], True)
        print(f"  {p}: model {pred:6.1f} s, measured {meas:6.1f} s, ratio {pred / meas:.2f}")
    print("the respond model against its measured jobs at N = 3600 (incremental, 13 loads x 5 "
          "thetas, CPU; benchmarks/response_cost.py):")
    for p, meas in MEASURED_RESPOND_3600.items():
        pred = model_respond_s("incremental", 3600, 13, 5)
        print(f"  {p}: model {pred:6.2f} s, measured {meas:6.2f} s, ratio {pred / meas:.2f}")
    print("\nthe alpha_c scan (each round waits for the one before):")
    for p, (per_round, status) in rounds_of.items():
        ends = [span[f"round {p} {k}"][1] for k in range(len(per_round))]
        desc = "; ".join(f"r{k} {','.join(afmt(a) for a in r)} (ends {e / 60:.0f} min)"
                         for k, (r, e) in enumerate(zip(per_round, ends)))
        print(f"  {p}: {len(per_round)} rounds x {len(sseeds)} seeds, {status}, alpha_c "
              f"{ac_scan[p]:.2f}; {desc}")
    print("  study angles: " + "; ".join(f"{p} {', '.join(a)}" for p, a in alphas.items()))
    cpu = defaultdict(float)
    count = defaultdict(int)
    for j, c in dag.cost.items():
        cpu[dag.rule[j]] += c
        count[dag.rule[j]] += 1
    total_cpu = sum(cpu.values())
    print("\nper rule: jobs, CPU (sum of job costs), share of all CPU")
    for rule in sorted(cpu, key=cpu.get, reverse=True):
        note = " (no cost model: --direct-s)" if rule.startswith("elastic_direct") else ""
        print(f"  {rule:26s} {count[rule]:5d} {cpu[rule] / 3600:7.2f} h  {cpu[rule] / total_cpu:6.1%}{note}")
    scan_end = max(span[last_round[p]][1] for p in last_round)
    print(f"\nCPU {total_cpu / 3600:.2f} h; predicted wall time on {args.cores} cores "
          f"{makespan / 3600:.2f} h (scan done at {scan_end / 3600:.2f} h; "
          f"lower bound CPU / cores {total_cpu / args.cores / 3600:.2f} h)")


if __name__ == "__main__":
    main()
