"""Where the CPU of a study run went, from its own benchmark files and layers.

    python benchmarks/run_costs.py results/paper [--by-angle]

Reads ``results/<scale>/benchmarks`` (Snakemake's per-job TSVs: ``cpu_time`` is user +
system seconds) and, for the preparation jobs (``prepare``, ``prepare_scan``), the layer
each wrote: its outcome, whether its AV flow came from the flow store, and, for a layer
prepared in ``flow_detect="shadow"`` (the default), when the early criterion would have
called it flowing (``info_flow_called_wall``, wall seconds since the protocol started).
Works on a finished run and on one still going (the jobs done so far).

Prints, per rule, the jobs and their summed CPU; per (rule, preparation) the static and
flowing layers and their mean CPU; and what the same jobs would have cost with
``flow_detect: on``: a called flowing layer's CPU less what it ran after its call
(``after_call``; the job is one thread on one core, so its wall and CPU time differ by the
start-up and I/O only). That is a figure measured on this run's own
layers, not a model: a layer the criterion never called keeps its cost. ``--by-angle``
adds one line per (rule, preparation, alpha).
"""
from __future__ import annotations

import csv
import math
import sys
from collections import defaultdict
from pathlib import Path

from incline.io import read_netcdf

LAYER_RULES = {"prepare": "layers", "prepare_scan": "alpha_c/layers"}


def _cpu(tsv: Path) -> float:
    with open(tsv, newline="") as fh:
        rows = list(csv.DictReader(fh, delimiter="\t"))
    try:
        return float(rows[-1]["cpu_time"])
    except (IndexError, KeyError, ValueError):
        return math.nan


def _layer(res: Path, rule: str, rel: tuple) -> dict | None:
    """The prepare job's layer (rel: prep, alphaA, seedS.tsv): outcome, AV store use, the
    criterion's call and the layer's own wall time; None if the layer is gone."""
    prep, alpha, seed = rel[0], rel[1], rel[2].removesuffix(".tsv")
    path = res / LAYER_RULES[rule] / prep / alpha / f"{seed}.nc"
    if not path.exists():
        return None
    a = read_netcdf(path).attrs
    return {"prep": prep, "alpha": float(alpha.removeprefix("alpha")), "outcome": str(a["outcome"]),
            "wall": float(a.get("wall_time", math.nan)),
            "called_wall": float(a.get("info_flow_called_wall", math.nan)),
            "called_time": float(a.get("info_flow_called_time", math.nan)),
            "t_end": float(a.get("info_t_settle", math.nan)),
            "t_flow": float(a.get("info_flow_time", 0.0)),
            "from_store": bool(a.get("info_flow_from_store", False))}


def after_call(lay: dict) -> float:
    """Wall seconds a flowing layer ran after the criterion's call (0 if never called).
    RL and GG: the layer's wall time less the call's (one clock, from the protocol's start).
    AV: the call's clock starts at the tilt, the layer's before its flow stage (absent when
    the flow came from the store), so the part after the call is taken in proportion to
    simulated time: wall x (t_end - t_call) / (t_end + t_flow), t_end and t_call since the
    tilt, t_flow the flow stage's time (0 from the store); both stages move every grain."""
    if lay["outcome"] != "flowing" or not math.isfinite(lay["called_wall"]):
        return 0.0
    if lay["prep"] == "AV":
        t_flow = 0.0 if lay["from_store"] else lay["t_flow"]
        return lay["wall"] * (lay["t_end"] - lay["called_time"]) / (lay["t_end"] + t_flow)
    return max(0.0, lay["wall"] - lay["called_wall"])


def costs(res: Path):
    """(per-rule {jobs, cpu}, the prepare jobs as dicts with cpu and cpu_on)."""
    bench = res / "benchmarks"
    rules = defaultdict(lambda: {"jobs": 0, "cpu": 0.0})
    layers = []
    for tsv in sorted(bench.rglob("*.tsv")):
        rel = tsv.relative_to(bench).parts
        rule = rel[0].removesuffix(".tsv")
        cpu = _cpu(tsv)
        if not math.isfinite(cpu):
            continue
        rules[rule]["jobs"] += 1
        rules[rule]["cpu"] += cpu
        if rule in LAYER_RULES and len(rel) == 4:
            lay = _layer(res, rule, rel[1:])
            if lay is None:
                continue
            saved = after_call(lay)
            layers.append(dict(lay, rule=rule, cpu=cpu, cpu_on=max(0.0, cpu - saved)))
    return dict(rules), layers


def main(argv) -> int:
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if argv else 2
    res = Path(argv[0])
    by_angle = "--by-angle" in argv[1:]
    if not (res / "benchmarks").is_dir():
        print(f"run_costs: {res}/benchmarks is not a folder (give results/<scale>)", file=sys.stderr)
        return 2
    rules, layers = costs(res)
    total = sum(r["cpu"] for r in rules.values())
    print(f"# {res}: {sum(r['jobs'] for r in rules.values())} jobs, {total / 3600:.2f} h of CPU")
    print("| rule | jobs | CPU (h) | share |")
    print("|---|---|---|---|")
    for name, r in sorted(rules.items(), key=lambda kv: -kv[1]["cpu"]):
        print(f"| {name} | {r['jobs']} | {r['cpu'] / 3600:.3f} | {r['cpu'] / total:.1%} |")
    groups = defaultdict(list)
    for lay in layers:
        groups[(lay["rule"], lay["prep"])].append(lay)
        if by_angle:
            groups[(lay["rule"], lay["prep"], lay["alpha"])].append(lay)
    print("\n| rule | prep | alpha | static | mean CPU static (s) | flowing | mean CPU flowing (s) "
          "| called | flowing CPU with flow_detect on (s) | CPU (h) | CPU with on (h) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for key in sorted(groups, key=lambda k: (k[0], k[1], k[2] if len(k) > 2 else -1)):
        g = groups[key]
        st = [x["cpu"] for x in g if x["outcome"] == "static"]
        fl = [x for x in g if x["outcome"] == "flowing"]
        called = [x for x in fl if math.isfinite(x["called_wall"])]
        mean = lambda v: f"{sum(v) / len(v):.1f}" if v else "-"   # noqa: E731
        print(f"| {key[0]} | {key[1]} | {key[2] if len(key) > 2 else 'all'} | {len(st)} | {mean(st)} "
              f"| {len(fl)} | {mean([x['cpu'] for x in fl])} | {len(called)} "
              f"| {mean([x['cpu_on'] for x in fl])} | {sum(x['cpu'] for x in g) / 3600:.3f} "
              f"| {sum(x['cpu_on'] for x in g) / 3600:.3f} |")
    saved = sum(x["cpu"] - x["cpu_on"] for x in layers)
    print(f"\nCPU of every job: {total / 3600:.2f} h; with flow_detect on (the same jobs, the called "
          f"flowing layers cut at their call): {(total - saved) / 3600:.2f} h; "
          f"CPU / 2 cores: {total / 7200:.2f} h and {(total - saved) / 7200:.2f} h")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
