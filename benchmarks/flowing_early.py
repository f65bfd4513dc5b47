"""Validation of the early flowing criterion (``incline.prepare.flowing``) against today's answer.

    python benchmarks/flowing_early.py run OUT.jsonl N PREP ALPHAS SEEDS [MAX_TIME] [FIELD=VALUE ...]
    python benchmarks/flowing_early.py table OUT.jsonl [OUT2.jsonl ...] [--window W]
        [--ke-min K] [--vx-min V] [--trend-tol T]
    python benchmarks/flowing_early.py from-layers OUT.jsonl LAYER.nc [LAYER.nc ...]

``from-layers`` appends the records of Layer files prepared in shadow mode (the default),
e.g. those of a study run, so that ``table`` validates the criterion on them (AV: the flow
stage's wall time is not in the file; its simulated time is). GG layers of a later commit also carry
what each whole-deposit relaxation between the drops did (``gg_relax``: per relaxation the
drop after which it ran, its time, whether it settled; its samples every 500 steps, kinetic
energy per grain and mean downhill velocity): the data for a call during the drops.

``run`` prepares each layer (PREP one of RL, AV, GG; ALPHAS and SEEDS comma-separated; one
thread, one layer at a time) with ``flow_detect="shadow"``: the criterion records when it
would have called the layer flowing while the run goes on to today's answer (static, or
flowing at MAX_TIME, default 1000). One JSON line per layer is appended to OUT.jsonl (a
rerun skips the layers already there; FIELD=VALUE: further PrepareConfig fields, e.g.
av_flow_alpha=18 as at the paper scale, kept in the record's ``extra``): outcome, settling time, the criterion's call (time
and wall seconds), wall seconds in all, and the own-dynamics samples (time, kinetic energy
per grain, mean downhill velocity). AV: the flow at av_flow_alpha does not depend on the
target angle, so it is run once per seed, saved as a state file and restored for every
angle (the same restart as the preparation's own checkpoint, bit for bit).

``table`` evaluates the criterion again on the recorded samples (with the defaults of
PrepareConfig, or the parameters given: the same function as the preparation uses, so with
the defaults it reproduces the recorded call) and prints one line per layer and the
summary: layers called flowing that stopped (false flowing: must be 0), flowing layers
never called, the margin (for the layers that stopped: the time they stopped and the
longest own-dynamics stretch over which they met the level thresholds; the smallest window
for which the criterion would call one of them), and the cost of a flowing layer with the
criterion on over today's (simulated time and wall time; AV's flow stage counted in both).
"""
from __future__ import annotations

import json
import math
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

from incline.dem.state import load_state, save_state
from incline.prepare import PrepareConfig
from incline.prepare import avalanche, grain_by_grain, rain
from incline.prepare.flowing import steady_flow


def _record(cfg, outcome, info, layer_vars, wall, wall_before=0.0, t_before=0.0):
    s = {k: [float(v) for v in layer_vars[k][1]] for k in ("flow_t", "flow_ke", "flow_vx", "flow_t0")}
    return dict(prep=cfg.prep, n=cfg.n_grains, alpha=cfg.alpha, seed=cfg.seed, max_time=cfg.max_time,
                outcome=outcome, t_settle=float(info["t_settle"]),
                called=float(info["flow_called_time"]), called_wall=float(info["flow_called_wall"]),
                wall=wall, wall_before=wall_before, t_before=t_before,
                ke_switch=cfg.ke_switch, par=[cfg.flow_window, cfg.flow_ke_min, cfg.flow_vx_min,
                                              cfg.flow_trend_tol], **s)


def run(out: Path, n: int, prep: str, alphas, seeds, max_time: float, extra=None):
    numba.set_num_threads(1)
    extra = dict(extra or {})
    key = json.dumps(extra, sort_keys=True)
    done = set()
    if out.exists():
        for line in out.read_text().splitlines():
            r = json.loads(line)
            done.add((r["prep"], r["n"], r["alpha"], r["seed"], r["max_time"],
                      json.dumps(r.get("extra", {}), sort_keys=True)))
    for seed in seeds:
        todo = [a for a in alphas if (prep, n, a, seed, max_time, key) not in done]
        if not todo:
            continue
        base = dict(prep=prep, n_grains=n, seed=seed, max_time=max_time, flow_detect="shadow", **extra)
        flowed = None
        if prep == "AV":   # the flow stage once per seed (it does not depend on alpha)
            cfg = PrepareConfig(alpha=todo[0], **base)
            cfg.validate()
            t0 = time.perf_counter()
            sim, info0, x0 = avalanche.av_flow(cfg, np.random.default_rng(seed))
            wall_flow = time.perf_counter() - t0
            tmp = tempfile.NamedTemporaryFile(suffix=".nc", delete=False)
            save_state(sim, tmp.name)
            flowed = (tmp.name, info0, x0, wall_flow, sim.time)
        for alpha in todo:
            cfg = PrepareConfig(alpha=alpha, **base)
            cfg.validate()
            t0 = time.perf_counter()
            if prep == "AV":
                path, info0, x0, wall_flow, t_flow = flowed
                sim, outcome, info, lv = avalanche.tilt_and_settle(load_state(path), cfg, dict(info0), x0)
                rec = _record(cfg, outcome, info, lv, time.perf_counter() - t0, wall_flow, t_flow)
            else:
                proto = rain.prepare_rl if prep == "RL" else grain_by_grain.prepare_gg
                sim, outcome, info, lv = proto(cfg, np.random.default_rng(seed))
                rec = _record(cfg, outcome, info, lv, time.perf_counter() - t0)
            if extra:
                rec["extra"] = extra
            with out.open("a") as f:
                f.write(json.dumps(rec) + "\n")
            print(f"{prep} N={n} alpha={alpha:g} seed={seed}: {outcome:8s} t_settle={rec['t_settle']:7.1f} "
                  f"called={rec['called']:7.1f} wall={rec['wall']:.0f}s", flush=True)
        if flowed:
            Path(flowed[0]).unlink()


def stretches(r):
    """[(t_start, t, ke, vx)] of each stretch of own dynamics of a record, in time order."""
    t, ke, vx, t0 = (np.asarray(r[q]) for q in ("flow_t", "flow_ke", "flow_vx", "flow_t0"))
    return [(s, t[t0 == s], ke[t0 == s], vx[t0 == s]) for s in np.unique(t0)]


def call_time(r, window, ke_min, vx_min, trend_tol):
    """The criterion replayed on the record's samples: the first call time, or NaN."""
    for t0, t, ke, vx in stretches(r):
        for i in range(len(t)):
            if steady_flow(t[:i + 1], ke[:i + 1], vx[:i + 1], t0, window, ke_min, vx_min, trend_tol):
                return float(t[i])
    return math.nan


def longest_level(r, ke_min, vx_min):
    """Longest run of consecutive samples of one stretch meeting both level thresholds (time)."""
    best = 0.0
    for _, t, ke, vx in stretches(r):
        ok = (ke >= ke_min) & (vx >= vx_min)
        start = None
        for i in range(len(t)):
            if ok[i]:
                start = t[i] if start is None else start
                best = max(best, t[i] - start)
            else:
                start = None
    return best


def held_level(r, window):
    """The largest kinetic energy per grain held at every sample of some window of that
    length inside one stretch (max over windows of the window's minimum)."""
    best = 0.0
    for t0, t, ke, _ in stretches(r):
        for i in range(len(t)):
            if t[i] - t0 >= window:
                best = max(best, float(ke[(t >= t[i] - window) & (t <= t[i])].min()))
    return best


def table(paths, par):
    rows = [json.loads(l) for p in paths for l in Path(p).read_text().splitlines()]
    rows.sort(key=lambda r: (r["n"], r["prep"], r["alpha"], r["seed"]))
    print(f"# criterion: window {par['window']:g}, ke_min {par['ke_min']:g}, vx_min {par['vx_min']:g}, "
          f"trend_tol {par['trend_tol']:g}")
    print(f"{'N':>5} {'prep':>4} {'alpha':>6} {'seed':>4} {'outcome':>8} {'t_settle':>8} {'called':>7} "
          f"{'recorded':>8} {'level_run':>9} {'wall':>6} {'wall_early':>10}")
    false_flow, missed, mismatch = [], [], 0
    for r in rows:
        c = call_time(r, par["window"], par["ke_min"], par["vx_min"], par["trend_tol"])
        r["c"] = c
        r["level"] = longest_level(r, par["ke_min"], par["vx_min"])
        same = r.get("par", [50.0, 0.05, 0.1, 0.05]) == [par[k] for k in ("window", "ke_min", "vx_min",
                                                                           "trend_tol")]
        if same and not (c == r["called"] or (math.isnan(c) and math.isnan(r["called"]))):
            mismatch += 1
        if r["outcome"] == "static" and not math.isnan(c):
            false_flow.append(r)
        if r["outcome"] == "flowing" and math.isnan(c):
            missed.append(r)
        # wall seconds at the call: recorded when the parameters are those of the run, else
        # interpolated in simulated time (a flowing layer's cost per time unit is even)
        r["cw"] = r["called_wall"] if same else r["wall"] * c / max(r["t_settle"], 1e-9)
        we = r["wall_before"] + r["cw"]
        print(f"{r['n']:>5} {r['prep']:>4} {r['alpha']:>6g} {r['seed']:>4} {r['outcome']:>8} "
              f"{r['t_settle']:>8.1f} {c:>7.1f} {r['called']:>8.1f} {r['level']:>9.1f} "
              f"{r['wall_before'] + r['wall']:>6.0f} {we:>10.0f}")
    print(f"# layers: {len(rows)}; static {sum(r['outcome'] == 'static' for r in rows)}, "
          f"flowing {sum(r['outcome'] == 'flowing' for r in rows)}")
    print(f"# FALSE FLOWING (called flowing, stopped): {len(false_flow)}"
          + "".join(f"\n#   {r['prep']} N={r['n']} alpha={r['alpha']:g} seed={r['seed']} called {r['c']:.1f}, "
                    f"stopped {r['t_settle']:.1f}" for r in false_flow))
    print(f"# flowing layers never called (they cost what they cost today): {len(missed)}")
    if par["default"]:
        print(f"# replayed calls that differ from those recorded with the same parameters: {mismatch}")
    for n in sorted({r["n"] for r in rows}):
        for prep in sorted({r["prep"] for r in rows if r["n"] == n}):
            sub = [r for r in rows if r["n"] == n and r["prep"] == prep]
            st = [r for r in sub if r["outcome"] == "static"]
            fl = [r for r in sub if r["outcome"] == "flowing" and not math.isnan(r["c"])]
            line = f"# N={n} {prep}: {len(st)} static, {len(sub) - len(st)} flowing"
            if st:
                held = max(held_level(r, par["window"]) for r in st)
                line += (f"; stopped layers: latest stop {max(r['t_settle'] for r in st):.1f}, longest "
                         f"level run {max(r['level'] for r in st):.1f} (window {par['window']:g}), "
                         f"largest KE/grain held over a window {held:.3g} (ke_min / it = "
                         + (f"{par['ke_min'] / held:.2f})" if held > 0 else "inf)"))
            if fl:
                calls = [r["c"] for r in fl]
                line += f"; calls at {min(calls):.1f}-{max(calls):.1f} (median {np.median(calls):.1f})"
                sim_ratio = [(r["t_before"] + r["c"]) / (r["t_before"] + r["max_time"]) for r in fl]
                line += f"; cost early/today (sim time) {np.mean(sim_ratio):.3f} (max {max(sim_ratio):.3f})"
                wr = [(r["wall_before"] + r["cw"]) / (r["wall_before"] + r["wall"]) for r in fl]
                line += f", (wall) {np.mean(wr):.3f} (max {max(wr):.3f})"
            print(line)
    print("\n| N | prep | alpha | layers | static | latest stop | largest KE/grain held by a stopped layer "
          "| flowing called | calls at | cost early/today (sim time) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for key in sorted({(r["n"], r["prep"], r["alpha"]) for r in rows}):
        sub = [r for r in rows if (r["n"], r["prep"], r["alpha"]) == key]
        st = [r for r in sub if r["outcome"] == "static"]
        fl = [r for r in sub if r["outcome"] == "flowing"]
        cl = [r for r in fl if not math.isnan(r["c"])]
        ratio = [(r["t_before"] + r["c"]) / (r["t_before"] + r["max_time"]) for r in cl]
        print(f"| {key[0]} | {key[1]} | {key[2]:g} | {len(sub)} | {len(st)} | "
              + (f"{max(r['t_settle'] for r in st):.0f}" if st else "-") + " | "
              + (f"{max(held_level(r, par['window']) for r in st):.3f}" if st else "-") + " | "
              + f"{len(cl)} of {len(fl)} | "
              + (f"{min(r['c'] for r in cl):.0f}-{max(r['c'] for r in cl):.0f}" if cl else "-") + " | "
              + (f"{np.mean(ratio):.2f}" if cl else "-") + " |")
    st = [r for r in rows if r["outcome"] == "static"]
    for w in (5, 10, 15, 20, 25, 30, 40, 50, 75, 100):
        bad = [r for r in st if not math.isnan(call_time(r, w, par["ke_min"], par["vx_min"],
                                                           par["trend_tol"]))]
        if bad:
            print(f"# smallest window (other parameters as above) calling a stopped layer flowing: {w:g} "
                  f"({len(bad)} layers)")
            break
    else:
        print("# no window >= 5 calls a stopped layer flowing with these thresholds")


def from_layers(out: Path, paths):
    from incline.io import read_netcdf
    with out.open("a") as f:
        for p in paths:
            ds = read_netcdf(p)
            a = ds.attrs
            if "flow_t" not in ds:
                print(f"# {p}: not prepared in shadow mode, skipped")
                continue
            rec = dict(prep=a["prep"], n=int(a["n_grains"]), alpha=float(a["alpha"]), seed=int(a["seed"]),
                       max_time=float(a["prep_max_time"]), outcome=a["outcome"],
                       t_settle=float(a["info_t_settle"]), called=float(a["info_flow_called_time"]),
                       called_wall=float(a["info_flow_called_wall"]), wall=float(a["wall_time"]),
                       wall_before=0.0, t_before=float(a.get("info_flow_time", 0.0)),
                       ke_switch=float(a["prep_ke_switch"]),
                       par=[float(a[f"prep_flow_{k}"]) for k in ("window", "ke_min", "vx_min", "trend_tol")],
                       **{k: [float(v) for v in ds[k].values] for k in ("flow_t", "flow_ke", "flow_vx", "flow_t0")})
            if "gg_relax_drop" in ds:   # GG: what each whole-deposit relaxation did (grain_by_grain.RELAX_RECORDS)
                rec["gg_relax"] = {k: [float(v) for v in ds[f"gg_relax_{k}"].values]
                                   for k in ("drop", "time", "settled", "i", "t", "ke", "vx")}
            f.write(json.dumps(rec) + "\n")


def main(argv):
    if argv[0] == "from-layers":
        from_layers(Path(argv[1]), argv[2:])
    elif argv[0] == "run":
        out, n, prep, alphas, seeds = argv[1], int(argv[2]), argv[3], argv[4], argv[5]
        rest = argv[6:]
        max_time = float(rest.pop(0)) if rest and "=" not in rest[0] else 1000.0
        extra = {}
        for kv in rest:
            k, v = kv.split("=", 1)
            try:
                extra[k] = float(v)
            except ValueError:
                extra[k] = v
        run(Path(out), n, prep, [float(a) for a in alphas.split(",")],
            [int(s) for s in seeds.split(",")], max_time, extra)
    elif argv[0] == "table":
        d = PrepareConfig()
        par = dict(window=d.flow_window, ke_min=d.flow_ke_min, vx_min=d.flow_vx_min,
                   trend_tol=d.flow_trend_tol)
        paths = []
        it = iter(argv[1:])
        for a in it:
            if a.startswith("--"):
                par[a[2:].replace("-", "_")] = float(next(it))
            else:
                paths.append(a)
        par["default"] = (par["window"], par["ke_min"], par["vx_min"], par["trend_tol"]) == (
            d.flow_window, d.flow_ke_min, d.flow_vx_min, d.flow_trend_tol)
        table(paths, par)
    else:
        raise SystemExit(__doc__)


if __name__ == "__main__":
    main(sys.argv[1:])
