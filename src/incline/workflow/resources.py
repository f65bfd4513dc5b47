"""Per-rule cluster resources (``runtime``, ``mem_mb``) fitted to the rules' benchmarks.

Every rule of the workflow writes a Snakemake benchmark (``results/<scale>/benchmarks/
<rule>/<wildcards>.tsv``: wall time ``s``, peak memory ``max_rss`` in MB, ...).  This module

* reads them, with what each job worked on: the grain count N, simulated time T, outcome and
  AV flow time from the job's Layer file, the loads and angles from its response file, the
  number of files a fan-in rule read (:func:`read_benchmarks`);
* fits one cost model per rule (:data:`MODELS`, :func:`fit`): wall time and memory, each
  linear in a few features of the job, by non-negative least squares on the relative error
  (the jobs' wall times span orders of magnitude; a relative fit weighs them alike);
* predicts, from the fitted coefficients and a scale's parameters only, the worst-case job of
  every rule at that scale and turns it into a request (:func:`predict`): ``runtime`` (minutes)
  ``= max(floor, ceil(runtime_factor * t / 60))``, ``mem_mb = ceil((mem_factor * m +
  mem_extra_mb) / 100) * 100``.

The models (N in thousands of grains, ``n`` = N / 1000):

``prepare`` (rules ``prepare`` and ``prepare_scan``, one command)
    ``t = a[prep] + b * T * n**p + g * n * [prep == GG]``: start-up, the DEM's cost per unit
    of simulated time, which grows as N**p (p fitted: cost per grain-step grows slightly with
    N), and GG's drops (N sequential local relaxations, each of a fixed-size region).  T is
    the simulated time of the whole-layer dynamics: RL's settling, AV's flow and settling,
    GG's final relaxation.  The worst case is a layer that flows to the time limit:
    T = max_time for RL and GG, T = T_flow(N) + max_time for AV (its flow stage is not
    capped by max_time), T_flow(N) = f * n**r fitted to the measured flow times, times the
    largest measured / fitted ratio.
    ``mem = m0 + m1 * n``.  Every memory model is its least-squares fit scaled up to cover the
    largest peak measured (an envelope).
``respond``
    ``t = a + b * n * loads * thetas`` (loads of one job = the batch), linear method; the
    dynamic relaxation and the incremental path have not been benchmarked by the workflow:
    their coefficients (:data:`DYNAMIC_S_PER_GRAIN_LOAD`, :data:`INCREMENTAL_S_PER_GRAIN_LOAD`,
    added per grain and (load, theta)) are the measurements of docs/response.md.
    ``mem = m0 + m1 * n``.
``micro``
    ``t = a + b * n``, ``mem = m0 + m1 * n``.
``outcomes``, ``alpha_c``, ``profiles``, ``micro_aggregate``, ``collect``
    ``t = a + b * files``, ``mem = m0 + m1 * files``: files read (layers, response files,
    seeds, datasets), from the scale's design.
``fit``, ``figures``, ``table1``
    constant (their inputs do not grow with N: profiles on a fixed grid, the summary).

Only numpy, scipy and xarray (dependencies of the package) are used.
"""
from __future__ import annotations

import csv
import datetime as _dt
import math
import re
import subprocess
from pathlib import Path

import numpy as np

#: the rules, each with its resources
RULES = ("prepare", "prepare_scan", "respond", "profiles", "fit", "micro",
         "micro_aggregate", "alpha_c", "outcomes", "collect", "figures", "table1")
PREPS = ("GG", "RL", "AV")

#: safety margins of :func:`predict` (recorded in the YAML file, which may change them)
SAFETY = {
    "runtime_factor": 3.0,      # measured wall time x 3
    "runtime_floor_min": 5,     # minutes, for a job submitted alone
    "grouped_floor_min": 2,     # minutes, for respond and micro: SLURM sums 20 of them
    "grouped_rules": ["respond", "micro"],
    "mem_factor": 1.5,
    "mem_extra_mb": 200,
}

#: the dynamic response (DEM relaxation) per grain and per (load, theta), seconds: the
#: measurement at N = 3600 of docs/response.md ("Speed"; docs/cluster.md); no workflow
#: benchmark
DYNAMIC_S_PER_GRAIN_LOAD = 14.8 / 3600
#: the incremental Coulomb path per grain and per (load, theta), seconds, on top of the
#: linear model: the mean respond job measured at N = 3600 (4.85 s of CPU for 13 loads x 5
#: thetas: RL and AV at alpha 10 and 14.5, GG at 10; benchmarks/response_cost.py,
#: docs/response.md "Cost at the paper scale") less the linear model's 2.34 s, per 3600 x 65;
#: GG near alpha_c costs far more (docs/response.md); no workflow benchmark
INCREMENTAL_S_PER_GRAIN_LOAD = 1.073e-05

P_GRID = np.round(np.arange(0.70, 1.801, 0.01), 2)


def _n(job):
    return job["N"] / 1000.0


# Features of a job: name -> f(job, p).  The models' coefficients multiply them.
FEATURES = {
    "1": lambda j, p: 1.0,
    "GG": lambda j, p: float(j.get("prep") == "GG"),
    "RL": lambda j, p: float(j.get("prep") == "RL"),
    "AV": lambda j, p: float(j.get("prep") == "AV"),
    "T*n^p": lambda j, p: j["T"] * _n(j) ** p,
    "n*GG": lambda j, p: _n(j) * float(j.get("prep") == "GG"),
    "n": lambda j, p: _n(j),
    "n*loads*thetas": lambda j, p: _n(j) * j["loads"] * j["thetas"],
    "files": lambda j, p: float(j["files"]),
}

#: rule -> (model name, runtime features, memory features, has the exponent p)
MODELS = {
    "prepare": (["GG", "RL", "AV", "T*n^p", "n*GG"], ["1", "n"], True),
    "respond": (["1", "n*loads*thetas"], ["1", "n"], False),
    "micro": (["1", "n"], ["1", "n"], False),
    "outcomes": (["1", "files"], ["1", "files"], False),
    "alpha_c": (["1", "files"], ["1", "files"], False),
    "profiles": (["1", "files"], ["1", "files"], False),
    "micro_aggregate": (["1", "files"], ["1", "files"], False),
    "collect": (["1", "files"], ["1", "files"], False),
    "fit": (["1"], ["1"], False),
    "figures": (["1"], ["1"], False),
    "table1": (["1"], ["1"], False),
}
#: the model of a rule, where it is not the rule's name (one command, two rules)
MODEL_OF_RULE = {"prepare_scan": "prepare"}


# --------------------------------------------------------------------------- reading

def _attrs(path):
    import xarray as xr
    with xr.open_dataset(path) as ds:
        return dict(ds.attrs), dict(ds.sizes)


def _wildcards(parts):
    """prep, alpha, seed, batch from a benchmark's path below its rule folder."""
    out = {}
    for part in parts:
        part = part.removesuffix(".tsv")
        if part in PREPS:
            out["prep"] = part
        for key in ("alpha", "seed", "batch"):
            m = re.fullmatch(rf"{key}(\d+(?:\.\d+)?)", part)
            if m:
                out[key] = m.group(1)
    return out


def _layer_job(job, path):
    attrs, _ = _attrs(path)
    job.update(N=int(attrs["n_grains"]), T=float(attrs["sim_time"]),
               outcome=str(attrs.get("outcome", "")), prep=job.get("prep") or str(attrs.get("prep", "")))
    if "info_flow_time" in attrs:
        job["flow_time"] = float(attrs["info_flow_time"])
        job["max_time"] = float(attrs.get("prep_max_time", math.nan))
        if float(attrs.get("info_flow_from_store", 0.0)) == 1.0:   # the flow was read, not run
            job["T"] -= job["flow_time"]
    job["commit"] = str(attrs.get("git_commit", ""))[:7]


def _count(res, pattern):
    return len(list(res.glob(pattern)))


def read_benchmarks(bench_dir):
    """The jobs of one ``results/<scale>/benchmarks`` folder: a list of dicts with ``rule``,
    ``s`` (wall time, seconds), ``max_rss`` (MB), the features the models need and
    ``source`` (the TSV's path).  A job whose inputs or outputs are gone is skipped."""
    bench_dir = Path(bench_dir)
    res = bench_dir.parent
    jobs = []
    for tsv in sorted(bench_dir.rglob("*.tsv")):
        rel = tsv.relative_to(bench_dir).parts
        rule = rel[0].removesuffix(".tsv")
        if rule not in RULES:
            continue
        with open(tsv, newline="") as fh:
            rows = list(csv.DictReader(fh, delimiter="\t"))
        if not rows:
            continue
        try:
            s, rss = float(rows[-1]["s"]), float(rows[-1]["max_rss"])
        except (KeyError, ValueError):
            continue                      # NA: a job too short to sample
        wc = _wildcards(rel[1:])
        job = {"rule": rule, "s": s, "max_rss": rss, "source": str(tsv), **wc}
        layer = None
        if "seed" in wc:
            sub = "alpha_c/layers" if rule == "prepare_scan" else "layers"
            layer = res / sub / wc["prep"] / f"alpha{wc['alpha']}" / f"seed{wc['seed']}.nc"
        try:
            if rule in ("prepare", "prepare_scan", "micro"):
                _layer_job(job, layer)
            elif rule == "respond":
                _layer_job(job, layer)
                resp = (res / "response" / wc["prep"] / f"alpha{wc['alpha']}"
                        / f"seed{wc['seed']}" / f"batch{wc['batch']}.nc")
                attrs, sizes = _attrs(resp)
                job.update(loads=int(sizes.get("load", 0)), thetas=int(sizes.get("theta", 0)),
                           method=str(attrs.get("method", "linear")))
            elif rule == "outcomes":
                job["files"] = _attrs(res / "layers" / "outcomes.nc")[1]["layer"]
            elif rule == "alpha_c":
                job["files"] = _count(res / "alpha_c" / "layers" / wc["prep"], "alpha*/seed*.nc")
            elif rule == "profiles":
                job["files"] = _count(res / "response" / wc["prep"] / f"alpha{wc['alpha']}",
                                      "seed*/batch*.nc")
            elif rule == "micro_aggregate":
                job["files"] = _count(res / "micro" / wc["prep"] / f"alpha{wc['alpha']}",
                                      "seed*.nc")
            elif rule == "collect":
                job["files"] = sum(_count(res / d, "*/*.nc")
                                   for d in ("profiles", "fit", "micro_aggregate")) \
                    + _count(res / "alpha_c", "*.nc") + 5
        except (OSError, KeyError, ValueError):
            continue
        jobs.append(job)
    return jobs


# --------------------------------------------------------------------------- fitting

def _design(features, jobs, p):
    return np.array([[FEATURES[f](j, p) for f in features] for j in jobs], float)


def _nnls_relative(X, y):
    """Non-negative coefficients minimising sum(((X beta - y) / y)^2)."""
    from scipy.optimize import nnls
    beta, _ = nnls(X / y[:, None], np.ones_like(y))
    rel = X @ beta / y - 1.0
    return beta, float(np.sum(rel ** 2))


def _independent(features, jobs):
    """The features, in order, that the jobs can tell apart: one that is zero on every job,
    or a combination of the ones before it (N the same on every job: no N term), is left out
    (its coefficient is 0), so that the simpler term keeps the cost."""
    used = []
    for f in features:
        X = _design(used + [f], jobs, 1.0)
        X = X / np.maximum(np.abs(X).max(axis=0), 1e-300)
        if np.linalg.matrix_rank(X, tol=1e-9) == len(used) + 1:
            used.append(f)
    return used


def _fit_linear(features, jobs, y, with_p):
    used = _independent(features, jobs)
    best = None
    for p in (P_GRID if with_p else [1.0]):
        beta, cost = _nnls_relative(_design(used, jobs, p), y)
        if best is None or cost < best[2] - 1e-12:
            best = (p, beta, cost)
    p, beta, _ = best
    coef = {f: 0.0 for f in features}
    coef.update({f: float(b) for f, b in zip(used, beta)})
    return coef, float(p)


def model_seconds(model, job):
    """Wall time of a job (seconds) from a fitted model."""
    p = model.get("p", 1.0)
    return float(sum(c * FEATURES[f](job, p) for f, c in model["runtime_s"].items()))


def model_mb(model, job):
    """Peak memory of a job (MB) from a fitted model."""
    return float(sum(c * FEATURES[f](job, 1.0) for f, c in model["mem_mb"].items()))


def _fit_flow_time(jobs):
    """AV flow time against N: T_flow = f * n**r (log-linear fit) and the largest ratio."""
    pts = [(j["N"], j["flow_time"]) for j in jobs if j.get("flow_time")]
    if not pts:
        return None
    n = np.array([q[0] for q in pts], float) / 1000.0
    t = np.array([q[1] for q in pts], float)
    if len(set(n)) > 1:
        r, logf = np.polyfit(np.log(n), np.log(t), 1)
    else:
        r, logf = 0.0, float(np.log(t).mean())
    fitted = np.exp(logf) * n ** r
    return {"f": float(np.exp(logf)), "r": float(r), "envelope": float(np.max(t / fitted))}


def fit(jobs):
    """{model name: fitted model} from a list of jobs (:func:`read_benchmarks`)."""
    models = {}
    for name, (rt_f, mem_f, with_p) in MODELS.items():
        sel = [j for j in jobs if MODEL_OF_RULE.get(j["rule"], j["rule"]) == name
               and j.get("method", "linear") == "linear"]
        if not sel:
            continue
        s = np.array([j["s"] for j in sel])
        rss = np.array([j["max_rss"] for j in sel])
        rt, p = _fit_linear(rt_f, sel, s, with_p)
        mem, _ = _fit_linear(mem_f, sel, rss, False)
        # memory: the fit raised to cover the largest peak measured (an envelope, not a mean)
        model = {"mem_mb": mem}
        cover = max(j["max_rss"] / model_mb(model, j) for j in sel)
        mem = {f: c * cover for f, c in mem.items()}
        model = {"runtime_s": rt, "mem_mb": mem, "jobs": len(sel)}
        if with_p:
            model["p"] = p
        if name == "prepare":
            flow = _fit_flow_time(sel)
            if flow:
                model["av_flow_time"] = flow
        ratio = np.array([model_seconds(model, j) for j in sel]) / s
        model["fit_ratio"] = _ratio_summary(ratio)
        if "N" in sel[0]:
            model["N_range"] = [int(min(j["N"] for j in sel)), int(max(j["N"] for j in sel))]
        models[name] = model
    return models


def _ratio_summary(ratio):
    ratio = np.asarray(ratio, float)
    return {"median": round(float(np.median(ratio)), 3), "min": round(float(ratio.min()), 3),
            "max": round(float(ratio.max()), 3)}


def validate(train, test):
    """Fit on ``train`` alone, predict the wall time of every job of ``test`` from its own
    features (N, T, loads, files): per model, the ratio predicted / measured (median, min,
    max), and how many test jobs the request (x runtime_factor) would have covered."""
    models = fit(train)
    out = {}
    for name, model in models.items():
        sel = [j for j in test if MODEL_OF_RULE.get(j["rule"], j["rule"]) == name
               and j.get("method", "linear") == "linear"]
        if not sel:
            continue
        groups = {"all": sel}
        if name == "prepare":
            # a preparation the fit has not seen has no cost of its own: not predicted
            seen = {j["prep"] for j in train if j["rule"] in ("prepare", "prepare_scan")}
            sel = [j for j in sel if j["prep"] in seen]
            groups = {"all": sel, **{p: [j for j in sel if j["prep"] == p] for p in PREPS}}
        for key, js in groups.items():
            if not js:
                continue
            pred = np.array([model_seconds(model, j) for j in js])
            meas = np.array([j["s"] for j in js])
            row = _ratio_summary(pred / meas)
            row["jobs"] = len(js)
            row["covered_x3"] = int(np.sum(SAFETY["runtime_factor"] * pred >= meas))
            out[name if key == "all" else f"{name}:{key}"] = row
    return out


# --------------------------------------------------------------------------- predicting

def _flow_budget(model, N):
    flow = model.get("av_flow_time")
    if not flow:
        return 0.0
    return flow["f"] * (N / 1000.0) ** flow["r"] * flow["envelope"]


def worst_jobs(P):
    """The largest job of every rule at a resolved scale ``P`` (the scale's parameters, as
    the workflow resolves them): {rule: job} or, for prepare and prepare_scan,
    {rule: {prep: job}}."""
    preps = list(P["preps"])
    # as many angles as fractions of alpha_c, where the scale gives those
    alphas = P["alphas"] if P.get("alpha_fractions") is None else P["alpha_fractions"]
    n_alphas = {p: len(alphas[p] if isinstance(alphas, dict) else alphas) for p in preps}
    n_seeds = len(P["seeds"])
    n_loads = int(P["n_loads"])
    batch = int(P.get("load_batch") or n_loads)
    scan = dict(P["alpha_c"])
    for key in ("n_grains", "max_time"):  # the scan's layers: the study's unless given
        if scan.get(key) is None:
            scan[key] = P[key]
    n_pairs = sum(n_alphas.values())
    jobs = {}
    for rule, N, max_time, pp in (("prepare", P["n_grains"], P["max_time"], preps),
                                  ("prepare_scan", scan["n_grains"], scan["max_time"],
                                   scan["preps"])):
        jobs[rule] = {p: {"rule": rule, "prep": p, "N": int(N), "max_time": float(max_time)}
                      for p in pp}
    jobs["respond"] = {"N": P["n_grains"], "loads": min(batch, n_loads),
                       "thetas": len(P["thetas"]), "method": P.get("method", "linear")}
    jobs["micro"] = {"N": P["n_grains"]}
    jobs["outcomes"] = {"files": n_seeds * n_pairs}
    first = scan["alphas"]  # the scan's first bracket, then one angle per round
    first = max(map(len, first.values())) if isinstance(first, dict) else len(first)
    jobs["alpha_c"] = {"files": (first + int(scan.get("max_rounds", 10))) * len(scan["seeds"])}
    jobs["profiles"] = {"files": n_seeds * math.ceil(n_loads / batch)}
    jobs["micro_aggregate"] = {"files": n_seeds}
    jobs["collect"] = {"files": 3 * n_pairs + len(scan["preps"]) + 5}
    for rule in ("fit", "figures", "table1"):
        jobs[rule] = {}
    return jobs


def request(seconds, mb, rule, safety):
    """(runtime in minutes, mem_mb) asked for a job measured or modelled at seconds, mb."""
    floor = (safety["grouped_floor_min"] if rule in safety["grouped_rules"]
             else safety["runtime_floor_min"])
    minutes = max(int(floor), math.ceil(safety["runtime_factor"] * seconds / 60.0))
    mem = int(math.ceil((safety["mem_factor"] * mb + safety["mem_extra_mb"]) / 100.0) * 100)
    return minutes, mem


def predict(fitted, P):
    """{rule: {"runtime": minutes, "mem_mb": MB}} at a resolved scale ``P``; for prepare and
    prepare_scan {rule: {prep: {...}}}.  ``fitted`` is the content of the YAML file."""
    models, safety = fitted["models"], {**SAFETY, **fitted.get("safety", {})}
    dynamic = fitted.get("dynamic_response_s_per_grain_load", DYNAMIC_S_PER_GRAIN_LOAD)
    incremental = fitted.get("incremental_response_s_per_grain_load",
                             INCREMENTAL_S_PER_GRAIN_LOAD)
    out = {}
    for rule, job in worst_jobs(P).items():
        model = models[MODEL_OF_RULE.get(rule, rule)]
        if rule in ("prepare", "prepare_scan"):
            out[rule] = {}
            for prep, j in job.items():
                T = j["max_time"] + (_flow_budget(model, j["N"]) if prep == "AV" else 0.0)
                j = {**j, "T": T}
                minutes, mem = request(model_seconds(model, j), model_mb(model, j), rule, safety)
                out[rule][prep] = {"runtime": minutes, "mem_mb": mem, "seconds": round(
                    model_seconds(model, j), 1), "T": round(T, 1)}
            continue
        seconds = model_seconds(model, job)
        if rule == "respond" and job["method"] in ("dynamic", "incremental"):
            per = dynamic if job["method"] == "dynamic" else incremental
            seconds += per * job["N"] * job["loads"] * job["thetas"]
        minutes, mem = request(seconds, model_mb(model, job), rule, safety)
        out[rule] = {"runtime": minutes, "mem_mb": mem, "seconds": round(seconds, 1)}
    return out


def load(path):
    import yaml
    with open(path) as fh:
        return yaml.safe_load(fh)


# --------------------------------------------------------------------------- command

def _git_commit():
    try:
        return subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _rounded(obj):
    if isinstance(obj, float):
        return float(f"{obj:.4g}")
    if isinstance(obj, dict):
        return {k: _rounded(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_rounded(v) for v in obj]
    return obj


def scale_of(bench_dir):
    """The scale of a ``results/<scale>/benchmarks`` folder (its parent's name)."""
    return Path(bench_dir).resolve().parent.name


def summary_table(jobs):
    """One row per (rule, prep, N): jobs, median and largest wall time, largest memory."""
    keys = sorted({(j["rule"], j.get("prep", ""), j.get("N", 0)) for j in jobs})
    rows = []
    for rule, prep, N in keys:
        js = [j for j in jobs if (j["rule"], j.get("prep", ""), j.get("N", 0)) == (rule, prep, N)]
        s = [j["s"] for j in js]
        name = " ".join(str(x) for x in (rule, prep, f"N={N}" if N else "") if x)
        rows.append(f"{name}: {len(js)} jobs, wall median {np.median(s):.1f} s, max "
                    f"{max(s):.1f} s, max_rss {max(j['max_rss'] for j in js):.0f} MB")
    return rows


def build(bench_dirs, command="", note=""):
    """The content of the resources YAML file: the fit on all the folders, a summary of each
    folder's jobs, and the cross-validation between every ordered pair of scales (folders
    of the same scale, ``results/<scale>/benchmarks``, count as one)."""
    per_dir = {str(d): read_benchmarks(d) for d in bench_dirs}
    jobs = [j for js in per_dir.values() for j in js]
    if not jobs:
        raise ValueError(f"no benchmark files with their layers under {list(per_dir)}")
    sources = []
    per_scale = {}
    for d, js in per_dir.items():
        per_scale.setdefault(scale_of(d), []).extend(js)
        commits = sorted({j["commit"] for j in js if j.get("commit")})
        sources.append({"dir": d, "scale": scale_of(d), "jobs": len(js),
                        "layer_commits": commits, "summary": summary_table(js)})
    validation = {}
    for a, ja in per_scale.items():
        for b, jb in per_scale.items():
            if a != b and ja and jb:
                validation[f"fit {a} -> predict {b}"] = validate(ja, jb)
    return _rounded({
        "created": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "git_commit": _git_commit(),
        "command": command,
        **({"note": note} if note else {}),
        "sources": sources,
        "safety": SAFETY,
        "dynamic_response_s_per_grain_load": DYNAMIC_S_PER_GRAIN_LOAD,
        "incremental_response_s_per_grain_load": INCREMENTAL_S_PER_GRAIN_LOAD,
        "models": fit(jobs),
        "validation": validation,
    })


HEADER = """\
# Per-rule cost models of the workflow, fitted to the rules' benchmark files by
#   {command}
# (src/incline/workflow/resources.py; docs/cluster.md, "How the values were chosen").
# The workflow (workflow/rules/common.smk, resource()) turns them and the chosen scale's
# parameters into each rule's runtime (minutes) and mem_mb; config.yaml `resources` and
# --set-resources win.
# Features: n = N / 1000; T simulated time (worst case: max_time, + the AV flow time);
# loads x thetas of one response job; files read by a fan-in rule.  runtime_s in seconds,
# mem_mb in MB; fit_ratio = fitted / measured wall time over the jobs of the fit.
"""


def write(content, out):
    import yaml
    text = HEADER.format(command=content.get("command") or "incline resources")
    text += yaml.safe_dump(content, sort_keys=False, default_flow_style=False, width=96)
    Path(out).write_text(text)
