"""Per-rule cluster resources (incline.workflow.resources, workflow/resources.yaml): the fit recovers
known cost coefficients from synthetic benchmark files, the committed models give sane,
N-monotonic requests for every rule at every scale and agree with independent N = 3600
measurements, the workflow passes them to its jobs, and config or --set-resources wins."""
from __future__ import annotations

import copy
import math
import re
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from incline.workflow import resources as R

ROOT = Path(__file__).resolve().parents[1]
FITTED = R.load(ROOT / "workflow" / "resources.yaml")
CONFIG = yaml.safe_load((ROOT / "config.yaml").read_text())
SCALES = sorted(CONFIG["scales"])

TSV_HEADER = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"


def write_bench(path: Path, s: float, rss: float):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(TSV_HEADER + f"{s:.6f}\t0:00:00\t{rss:.6f}\t0\t0\t0\t0\t0\t50\t{s:.6f}\n")


def write_nc(path: Path, sizes=None, **attrs):
    path.parent.mkdir(parents=True, exist_ok=True)
    sizes = sizes or {"grain": 1}
    ds = xr.Dataset({"x": (tuple(sizes), np.zeros(tuple(sizes.values())))}, attrs=attrs)
    ds.to_netcdf(path)


# the cost model of the synthetic "measurements"
TRUE = {"a": {"GG": 15.0, "RL": 2.0, "AV": 4.0}, "b": 0.05, "p": 1.25, "g": 40.0,
        "m0": 200.0, "m1": 12.0}


def true_prepare(prep, N, T):
    n = N / 1000
    return TRUE["a"][prep] + TRUE["b"] * T * n ** TRUE["p"] + TRUE["g"] * n * (prep == "GG")


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    """A results/<scale>/ folder with benchmark files and the layers and responses they
    ran on, whose wall times follow TRUE exactly."""
    res = tmp_path_factory.mktemp("synth") / "results" / "synth"
    rng = np.random.default_rng(0)
    k = 0
    for prep in R.PREPS:
        for N in (100, 300, 900, 1600):
            for seed in range(3):
                T = float(rng.uniform(20, 400))
                attrs = {"n_grains": N, "sim_time": T, "outcome": "static", "prep_max_time": 400.0}
                if prep == "AV":
                    attrs["info_flow_time"] = 100.0 * (N / 1000) ** 0.25 * (1 + 0.1 * seed)
                k += 1
                wc = Path(prep) / f"alpha{k}" / f"seed{seed}"
                write_nc(res / "layers" / f"{wc}.nc", **attrs)
                write_bench(res / "benchmarks" / "prepare" / f"{wc}.tsv",
                            true_prepare(prep, N, T), TRUE["m0"] + TRUE["m1"] * N / 1000)
                loads, thetas = int(rng.integers(1, 14)), int(rng.integers(1, 6))
                write_nc(res / "response" / wc / "batch0.nc",
                         {"load": loads, "theta": thetas}, method="linear")
                write_bench(res / "benchmarks" / "respond" / wc / "batch0.tsv",
                            1.5 + 0.02 * N / 1000 * loads * thetas, 220 + 5 * N / 1000)
    return res / "benchmarks"


def test_an_av_layer_that_read_its_flow_from_the_store_is_timed_without_it(tmp_path):
    """The job simulated sim_time - flow_time (incline.prepare.flow_store): that is its T."""
    common = {"n_grains": 900, "sim_time": 500.0, "outcome": "static", "prep_max_time": 1000.0,
              "info_flow_time": 200.0}
    for flag, T in ((1.0, 300.0), (0.0, 500.0), (None, 500.0)):
        extra = {} if flag is None else {"info_flow_from_store": flag}
        write_nc(tmp_path / "l.nc", **common, **extra)
        job = {"prep": "AV"}
        R._layer_job(job, tmp_path / "l.nc")
        assert job["T"] == T and job["flow_time"] == 200.0


def test_fit_recovers_known_coefficients(synthetic):
    jobs = R.read_benchmarks(synthetic)
    assert {j["rule"] for j in jobs} == {"prepare", "respond"}
    assert len(jobs) == 2 * 3 * 4 * 3
    models = R.fit(jobs)
    prep = models["prepare"]
    assert prep["p"] == pytest.approx(TRUE["p"], abs=1e-9)
    rt = prep["runtime_s"]
    for p in R.PREPS:
        assert rt[p] == pytest.approx(TRUE["a"][p], rel=1e-6)
    assert rt["T*n^p"] == pytest.approx(TRUE["b"], rel=1e-6)
    assert rt["n*GG"] == pytest.approx(TRUE["g"], rel=1e-6)
    assert prep["mem_mb"]["1"] == pytest.approx(TRUE["m0"], rel=1e-6)
    assert prep["mem_mb"]["n"] == pytest.approx(TRUE["m1"], rel=1e-6)
    assert prep["fit_ratio"]["min"] == pytest.approx(1) and prep["fit_ratio"]["max"] == pytest.approx(1)
    # the AV flow time, 100 n^0.25 (1, 1.1, 1.2 by seed): exponent and upper envelope
    flow = prep["av_flow_time"]
    assert flow["r"] == pytest.approx(0.25, abs=1e-6)
    assert flow["f"] * flow["envelope"] == pytest.approx(120.0, rel=1e-6)
    resp = models["respond"]["runtime_s"]
    assert resp["1"] == pytest.approx(1.5, rel=1e-6)
    assert resp["n*loads*thetas"] == pytest.approx(0.02, rel=1e-6)


def test_fit_with_one_N_has_no_N_term(synthetic, tmp_path):
    """Jobs all at one N cannot tell an N term from the constant: the constant keeps it."""
    jobs = [j for j in R.read_benchmarks(synthetic) if j["rule"] == "respond" and j["N"] == 900]
    for j in jobs:
        j["loads"], j["thetas"] = 4, 2
        j["s"] = 3.0
    model = R.fit(jobs)["respond"]
    assert model["runtime_s"]["1"] == pytest.approx(3.0)
    assert model["runtime_s"]["n*loads*thetas"] == 0.0


def test_validation_predicts_held_out_scale(synthetic):
    jobs = R.read_benchmarks(synthetic)
    small = [j for j in jobs if j["N"] <= 300]
    large = [j for j in jobs if j["N"] > 300]
    val = R.validate(small, large)
    # exact synthetic costs: extrapolating from N <= 300 to N = 900-1600 is exact
    for key in ("prepare", "prepare:GG", "prepare:RL", "prepare:AV", "respond"):
        assert val[key]["median"] == pytest.approx(1.0, abs=1e-6), key
        assert val[key]["covered_x3"] == val[key]["jobs"]


def scale_params(scale, **over):
    P = copy.deepcopy(CONFIG["scales"][scale])
    P.update(over)
    return P


@pytest.mark.parametrize("scale", SCALES)
def test_committed_models_give_every_rule_at_every_scale(scale):
    P = scale_params(scale)
    got = R.predict(FITTED, P)
    assert set(got) == set(R.RULES)
    safety = FITTED["safety"]
    for rule, req in got.items():
        reqs = req.values() if rule in ("prepare", "prepare_scan") else [req]
        if rule == "prepare":
            assert set(req) == set(P["preps"])
        for r in reqs:
            assert isinstance(r["runtime"], int) and isinstance(r["mem_mb"], int), (rule, r)
            floor = (safety["grouped_floor_min"] if rule in safety["grouped_rules"]
                     else safety["runtime_floor_min"])
            assert r["runtime"] >= floor
            assert r["runtime"] >= math.ceil(safety["runtime_factor"] * r["seconds"] / 60)
            # every process starts Python, numpy, numba, xarray: 150-270 MB measured
            assert 400 <= r["mem_mb"] <= 2000, (rule, r)
            assert r["mem_mb"] % 100 == 0


def test_models_are_physical():
    prep = FITTED["models"]["prepare"]
    rt = prep["runtime_s"]
    # cost per grain and unit of simulated time: grows with N, at most a little faster
    assert 0.9 <= prep["p"] <= 1.6
    assert rt["T*n^p"] > 0 and rt["n*GG"] > 0
    # start-up of RL and AV: seconds; GG's larger (its drop kernels)
    assert 0.5 < rt["RL"] < 10 and 0.5 < rt["AV"] < 10 and rt["GG"] > rt["RL"]
    # a flowing layer runs to max_time (5 times a static RL layer's T): where the DEM, not
    # the start-up, dominates, it costs several times more
    for N in (1600, 3600):
        static = R.model_seconds(prep, {"prep": "RL", "N": N, "T": 80.0})
        flowing = R.model_seconds(prep, {"prep": "RL", "N": N, "T": 400.0})
        assert flowing > 2 * static
    # memory: dominated by the interpreter, not by N (a layer of 3600 discs is kilobytes)
    for name in ("prepare", "respond", "micro"):
        m = FITTED["models"][name]["mem_mb"]
        assert 150 < m["1"] < 300 and m.get("n", 0) < 50, name


# Independent measurements at N = 3600 (not in the fit, 2.25 times its largest N): wall time
# of one layer, seconds, and its simulated time T where known.
N3600 = [
    # RL alpha 0 seed 0, static, T = 80.75: 16.5 s wall (docs/cluster.md, commit 6f9753a)
    ("RL", 80.75, 16.5),
    # AV alpha 0 seed 0, static, flow 218.6 + settling 54.3: 106.5 s of protocol (commit ff16a95)
    ("AV", 272.9, 106.5 + 2.0),
    # GG alpha 0 seed 0, static: 161 s (docs/prepare.md); its final relaxation about 10-25
    ("GG", 20.0, 161.0),
]


@pytest.mark.parametrize("prep, T, wall", N3600)
def test_model_extrapolates_to_N3600(prep, T, wall):
    pred = R.model_seconds(FITTED["models"]["prepare"], {"prep": prep, "N": 3600, "T": T})
    # within the runtime factor both ways: the request (x3) covers it, and is not absurd
    factor = FITTED["safety"]["runtime_factor"]
    assert wall / factor <= pred <= wall * factor, (prep, pred, wall)


def test_av_flow_budget_covers_the_measured_flow():
    prep = FITTED["models"]["prepare"]
    flow = prep["av_flow_time"]
    # flow time measured at N = 3600: 218.6 time units (steady after 6.8 L)
    budget = flow["f"] * 3.6 ** flow["r"] * flow["envelope"]
    assert 218.6 <= budget <= 3 * 218.6
    P = scale_params("paper")
    av = R.predict(FITTED, P)["prepare"]["AV"]
    assert av["T"] == pytest.approx(P["max_time"] + budget, rel=1e-3)


@pytest.mark.parametrize("prep", R.PREPS)
def test_resources_grow_with_N_and_max_time(prep):
    last = None
    for N in (100, 200, 400, 900, 1600, 3600, 8000, 20000):
        got = R.predict(FITTED, scale_params("paper", n_grains=N))
        r, resp = got["prepare"][prep], got["respond"]
        now = (r["seconds"], r["runtime"], r["mem_mb"], resp["mem_mb"])
        if last:
            assert now[0] > last[0]
            assert all(a >= b for a, b in zip(now[1:], last[1:]))
        last = now
    big = R.predict(FITTED, scale_params("paper", n_grains=20000))["prepare"][prep]
    assert big["runtime"] > 60  # an hour and more at N = 20000
    short = R.predict(FITTED, scale_params("paper", max_time=100))["prepare"][prep]
    long = R.predict(FITTED, scale_params("paper", max_time=1000))["prepare"][prep]
    assert long["seconds"] > short["seconds"] and long["runtime"] >= short["runtime"]


def test_paper_scale_requests():
    got = R.predict(FITTED, scale_params("paper"))
    prep = got["prepare"]
    # per layer: GG (N sequential drops) > AV (flow stage + max_time) > RL (max_time)
    assert prep["GG"]["seconds"] > prep["AV"]["seconds"] > prep["RL"]["seconds"]
    assert 5 <= prep["RL"]["runtime"] <= prep["AV"]["runtime"] <= prep["GG"]["runtime"] <= 60
    # the scan's layers are 4 times smaller: no more than the layers'
    for p in R.PREPS:
        assert got["prepare_scan"][p]["runtime"] <= prep[p]["runtime"]
    # the linear response is start-up dominated: a group of 20 asks well under the old 10 h
    assert 20 * got["respond"]["runtime"] <= 60
    # the dynamic relaxation, 14.8 s per (load, theta) at N = 3600: 13 x 5 of them per job
    dyn = R.predict(FITTED, scale_params("paper", method="dynamic"))["respond"]
    assert dyn["seconds"] == pytest.approx(got["respond"]["seconds"] + 14.8 * 13 * 5, rel=1e-3)
    assert dyn["runtime"] >= 3 * 14.8 * 13 * 5 / 60
    # batches of one load: the request shrinks with the batch
    one = R.predict(FITTED, scale_params("paper", method="dynamic", load_batch=1))["respond"]
    assert one["seconds"] < dyn["seconds"] / 10
    # the incremental path: its per-grain cost on top of the linear model
    inc = R.predict(FITTED, scale_params("paper", method="incremental"))["respond"]
    extra = R.INCREMENTAL_S_PER_GRAIN_LOAD * 3600 * 13 * 5
    assert inc["seconds"] == pytest.approx(got["respond"]["seconds"] + extra, abs=0.1)  # rounded
    assert got["respond"]["seconds"] < inc["seconds"] < dyn["seconds"] / 10


# ------------------------------------------------------------------ through the workflow

from test_workflow import copy_workflow, snakemake  # noqa: E402


def dry_run_jobs(wf, *config, extra=()):
    out = snakemake(wf, "-n", "--config", *config, *extra)
    jobs = []
    for block in re.split(r"\n(?=(?:rule|checkpoint) \w+:)", out.stdout + out.stderr):
        m = re.match(r"(?:rule|checkpoint) (\w+):", block)
        res = re.search(r"resources: (.*)", block)
        if not m or not res:
            continue
        wc = re.search(r"wildcards: (.*)", block)
        jobs.append({
            "rule": m.group(1),
            "wildcards": dict(kv.split("=", 1) for kv in wc.group(1).split(", ")) if wc else {},
            "resources": dict(kv.split("=", 1) for kv in res.group(1).split(", ")),
        })
    return jobs


@pytest.fixture(scope="module")
def wf(tmp_path_factory):
    return copy_workflow(tmp_path_factory.mktemp("wf_res"))


def test_paper_dry_run_shows_derived_resources(wf):
    # absolute angles: scale=paper's alpha_fractions make its layers wait for the scan
    jobs = dry_run_jobs(wf, "scale=paper", "alphas=[0,4,8,12,14,16,18,19,20,20.5,21]")
    want = R.predict(FITTED, scale_params("paper", alpha_fractions=None,
                                          alphas=[0, 4, 8, 12, 14, 16, 18, 19, 20, 20.5, 21]))
    seen = set()
    for job in jobs:
        rule = job["rule"]
        if rule not in want:
            continue
        w = want[rule][job["wildcards"]["prep"]] if rule in ("prepare", "prepare_scan") \
            else want[rule]
        assert int(job["resources"]["runtime"]) == w["runtime"], job
        assert int(job["resources"]["mem_mb"]) == w["mem_mb"], job
        seen.add(rule)
    # respond, profiles and fit come after the outcomes checkpoint: not in the dry run
    assert seen >= {"prepare", "prepare_scan", "micro", "micro_aggregate", "alpha_c",
                    "outcomes", "collect", "figures", "table1"}
    runtimes = {p: {int(j["resources"]["runtime"]) for j in jobs
                    if j["rule"] == "prepare" and j["wildcards"]["prep"] == p} for p in R.PREPS}
    assert all(len(v) == 1 for v in runtimes.values())
    assert min(runtimes["GG"]) > min(runtimes["RL"])


def test_config_and_set_resources_override(wf):
    jobs = dry_run_jobs(wf, "scale=paper", "alphas=[0,4,8,12,14,16,18,19,20,20.5,21]",
                        "resources={prepare: {runtime: 123}}",
                        extra=("--set-resources", "prepare_scan:mem_mb=777"))
    want = R.predict(FITTED, scale_params("paper"))
    prep = [j for j in jobs if j["rule"] == "prepare"]
    scan = [j for j in jobs if j["rule"] == "prepare_scan"]
    sp = scale_params("paper")["alpha_c"]
    assert len(prep) == 330
    # the scan's round 0: its bracket (2 angles per preparation) x its seeds
    assert len(scan) == sum(len(a) for a in sp["alphas"].values()) * len(sp["seeds"]) == 24
    for j in prep:  # the runtime given, the derived memory
        assert j["resources"]["runtime"] == "123"
        assert int(j["resources"]["mem_mb"]) == want["prepare"][j["wildcards"]["prep"]]["mem_mb"]
    for j in scan:
        assert j["resources"]["mem_mb"] == "777"
        assert int(j["resources"]["runtime"]) == \
            want["prepare_scan"][j["wildcards"]["prep"]]["runtime"]


def test_n_grains_override_raises_the_request(wf):
    jobs = dry_run_jobs(wf, "scale=paper", "n_grains=12000", "preps=[GG]")
    # scale=paper's layers wait for its scan, whose layers have the study's N
    got = {int(j["resources"]["runtime"]) for j in jobs
           if j["rule"] == "prepare_scan" and j["wildcards"]["prep"] == "GG"}
    paper = R.predict(FITTED, scale_params("paper"))["prepare"]["GG"]["runtime"]
    big = R.predict(FITTED, scale_params("paper", n_grains=12000))["prepare"]["GG"]["runtime"]
    assert got == {big} and big > 2 * paper
