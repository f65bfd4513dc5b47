"""One real end-to-end run of a reduced smoke study (tiny layers, two preparations, one
super-critical angle whose layers flow), in a temporary copy of the workflow; then the rule
outputs, the rerun behaviour (nothing to do; only what is missing; params changes) and the
HTML report."""
from __future__ import annotations

import csv
from pathlib import Path
import math

import numpy as np
import pytest

from incline.io import read_netcdf

from test_workflow import copy_workflow, job_counts, local_env, snakemake, snakemake_installed

pytestmark = [pytest.mark.slow, pytest.mark.usefixtures(snakemake_installed.__name__)]

REDUCED = [
    "preps=[RL,AV]", "alphas=[0,30]", "seeds=[0]", "n_grains=60", "aspect=0.5", "max_time=100",
    "n_loads=3", "load_batch=2", "thetas=[0,-60]", "coarse_graining_w=2.0",
    "alpha_c={preps: [RL], alphas: [10, 30], seeds: [0], n_grains: 60, aspect: 0.5, max_time: 100,"
    " resolution: 20, max_rounds: 2}",
]
RES = "results/smoke"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    wf = copy_workflow(tmp_path_factory.mktemp("run"))
    out = snakemake(wf, "--cores", "2", "--config", *REDUCED)
    return wf, out


def test_run_completes(run):
    """Every figure is a picture (PNG decoded: drawn, not blank; PDF with pages) and every
    rule wrote its log and benchmark."""
    import matplotlib.image as mpimg

    wf, out = run
    assert read_netcdf(wf / RES / "summary.nc").sizes["prep"] == 2
    for f in ("fig1_layer", "fig2_profiles", "fig3_fitting", "fig4_moduli", "fig5_micro",
              "fig6_mobilisation"):
        img = mpimg.imread(wf / RES / "figures" / f"{f}.png")
        assert img.ndim == 3 and min(img.shape[:2]) > 100, (f, img.shape)
        ink = (img[..., :3] < 0.9).any(axis=-1).mean()     # pixels that are not white
        assert 0.01 < ink < 0.9, (f, ink)
        pdf = (wf / RES / "figures" / f"{f}.pdf").read_bytes()
        assert pdf.startswith(b"%PDF-") and b"/Type /Page" in pdf, f
    # every rule wrote its log and benchmark
    assert any((wf / "logs/smoke/prepare").rglob("*.log"))
    assert any((wf / RES / "benchmarks/prepare").rglob("*.tsv"))


def test_flowing_layers_are_counted_not_fitted(run):
    wf, _ = run
    s = read_netcdf(wf / RES / "summary.nc")
    out = read_netcdf(wf / RES / "layers/outcomes.nc")
    flowing = {(str(p), float(a)) for p, a, o in zip(out["layer_prep"].values, out["layer_alpha"].values,
                                                     out["layer_outcome"].values) if o != "static"}
    assert ("RL", 30.0) in flowing or ("AV", 30.0) in flowing, "the super-critical layers must flow"
    for p in ("RL", "AV"):
        for a in (0.0, 30.0):
            st = int(s["fit_status"].sel(prep=p, alpha=a))
            code = int(s["layer_outcome"].sel(prep=p, alpha=a, seed=0))
            assert st == (1 if code == 1 else 0)
            assert int(s["n_flowing"].sel(prep=p, alpha=a)) == (code == 0)
            if st:
                for v in ("G_over_E1", "E2_over_E1", "tau", "nu21"):
                    assert np.isfinite(float(s[v].sel(prep=p, alpha=a))), v
                assert np.isfinite(s["sigma"].sel(prep=p, alpha=a).values).all()
            else:
                assert np.isnan(float(s["G_over_E1"].sel(prep=p, alpha=a)))
    assert s.attrs["n_layers_flowing"] == len(flowing)


def test_summary_conventions(run):
    wf, _ = run
    s = read_netcdf(wf / RES / "summary.nc")
    for k in ("incline_version", "git_commit", "config_sha256", "created", "scale"):
        assert k in s.attrs, k
    for name, v in s.variables.items():
        if name in s.dims and name not in ("prep", "alpha", "seed", "theta", "t"):
            continue
        assert "units" in v.attrs and "long_name" in v.attrs, name
    assert list(s["prep"].values) == ["RL", "AV"]
    # the bulk (3 <d> from either boundary) of so thin a layer is empty: profiles only
    assert np.isfinite(s["Z_profile"].sel(prep="AV", alpha=0.0)).any()
    assert s["static_fraction"].sel(prep="RL").notnull().any()


def test_response_sum_rules(run):
    """The substrate carries the whole overload: per load, the period integral of the
    bottom sigma_nn is cos(theta) F0 and of sigma_tn sin(theta) F0 (1 %)."""
    wf, _ = run
    files = sorted((wf / RES / "response").rglob("*.nc"))
    assert files
    for f in files:
        r = read_netcdf(f)
        th = np.radians(r["theta"].values)
        assert np.allclose(r["sum_nn"].values, np.cos(th), atol=0.01), f
        assert np.allclose(r["sum_tn"].values, np.sin(th), atol=0.01), f


def test_load_batches_split_the_loads(run):
    """Two response jobs per static layer (3 loads by 2): the same load grains as one job."""
    wf, _ = run
    from incline.response.loads import choose_load_grains
    for layer in sorted((wf / RES / "layers").rglob("seed*.nc")):
        lay = read_netcdf(layer)
        if lay.attrs["outcome"] != "static":
            continue
        d = wf / RES / "response" / layer.parent.parent.name / layer.parent.name / layer.stem
        b0, b1 = read_netcdf(d / "batch0.nc"), read_netcdf(d / "batch1.nc")
        want = choose_load_grains(lay, 3, int(lay.attrs["seed"]))
        got = np.concatenate([b0["load_grain"].values, b1["load_grain"].values])
        assert b0.sizes["load"] == min(2, want.size) and np.array_equal(got, want)


def test_table_rows_are_the_fits(run):
    """table1.csv: one row per fit, its numbers those of the fit files (6 digits)."""
    wf, _ = run
    s = read_netcdf(wf / RES / "summary.nc")
    rows = list(csv.DictReader(open(wf / RES / "figures/table1.csv")))
    assert len(rows) == int(s["fit_status"].sum()) >= 1
    for r in rows:
        fit = read_netcdf(wf / RES / "fit" / r["prep"] / f"alpha{float(r['alpha']):g}.nc")
        for name in ("G_over_E1", "E2_over_E1", "nu21", "tau", "Delta_min"):
            assert math.isfinite(float(r[name]))
            assert float(r[name]) == pytest.approx(float(fit[name]), rel=1e-5), (r, name)


def test_rerun_does_nothing(run):
    wf, _ = run
    out = snakemake(wf, "-n", "--cores", "2", "--config", *REDUCED)
    assert "Nothing to be done" in out.stdout + out.stderr, out.stdout


def test_rerun_recomputes_only_what_is_missing(run):
    """As after a kill: the jobs not yet run are missing their outputs (Snakemake itself
    reruns the ones it marked incomplete); only those and what depends on them run again."""
    wf, _ = run
    for f in ("micro_aggregate/AV/alpha0.nc", "summary.nc"):
        (wf / RES / f).unlink()
    out = snakemake(wf, "-n", "--cores", "2", "--quiet", "rules", "--config", *REDUCED)
    counts = job_counts(out.stdout + out.stderr)
    assert counts.get("micro_aggregate") == 1 and counts.get("collect") == 1, counts
    for rule in ("prepare", "prepare_scan", "respond", "profiles", "fit", "micro", "alpha_c"):
        assert rule not in counts, rule
    snakemake(wf, "--cores", "2", "--config", *REDUCED)


def test_changed_parameter_reruns_what_it_affects(run):
    wf, _ = run
    out = snakemake(wf, "-n", "--cores", "2", "--config", *REDUCED[:-2], "coarse_graining_w=2.5", REDUCED[-1])
    text = out.stdout + out.stderr
    counts = job_counts(text)
    assert counts.get("respond", 0) >= 1, text
    assert "prepare" not in counts and "micro" not in counts
    assert "Params have changed" in text


def test_report(run):
    wf, _ = run
    snakemake(wf, "--report", "report.html", "--config", *REDUCED)
    html = (wf / "report.html").read_text(errors="replace")
    assert "fig2_profiles.png" in html and "table1.csv" in html


def test_intermediate_datasets(run):
    """Profiles count their loads and layers; the alpha_c scan is a fraction per angle."""
    wf, _ = run
    out = read_netcdf(wf / RES / "layers/outcomes.nc")
    for f in sorted((wf / RES / "profiles").rglob("*.nc")):
        p = read_netcdf(f)
        static = sum(1 for q, a, o in zip(out["layer_prep"].values, out["layer_alpha"].values,
                                          out["layer_outcome"].values)
                     if q == p.attrs["prep"] and a == p.attrs["alpha"] and o == "static")
        assert len(set(np.atleast_1d(p.attrs["layer_seeds"]))) == static
        assert p.attrs["n_loads"] <= 3 * static
        assert (p["sigma_std"].values > 0).all()
    ac = read_netcdf(wf / RES / "alpha_c/RL.nc")
    f = ac["static_fraction"].values
    assert np.all((f >= 0) & (f <= 1)) and ac["alpha"].size == 2
    fits = sorted((wf / RES / "fit").rglob("*.nc"))
    assert fits
    for f in fits:
        fit = read_netcdf(f)
        prof = read_netcdf(wf / RES / "profiles" / f.parent.name / f.name)
        # Delta_min is the misfit of the stored fitted profiles to the stored profiles
        dims = ("theta", "component", "t")
        sel = dict(theta=fit["theta"].values, component=fit["component"].values)
        sig = prof["sigma"].sel(sel).transpose(*dims).values
        std = prof["sigma_std"].sel(sel).transpose(*dims).values
        model = fit["sigma_fit"].transpose(*dims).values
        delta = np.sqrt(np.sum(((sig - model) / std) ** 2) / sig.shape[-1])
        assert float(fit["Delta_min"]) == pytest.approx(delta, rel=1e-6), f
        # the best tau refines the minimum of the stored Delta(tau) curve (within its +-2 deg)
        curve = fit["Delta_tau"].values
        assert float(fit["Delta_min"]) <= curve.min() * (1 + 1e-12), f
        tau0 = float(fit["tau_grid"].values[np.argmin(curve)])
        assert abs((float(fit["tau"]) - tau0 + 90.0) % 180.0 - 90.0) <= 2.0 + 1e-9, f


def test_sigkill_then_make_run_resumes(run):
    """Snakemake killed with SIGKILL while a job runs (here the summary's): the command of
    `make run` (the recover step, then snakemake --rerun-incomplete) resumes without a
    manual --unlock, redoes the cut job and the summary comes out bit for bit as before."""
    import os
    import signal
    import subprocess
    import sys
    import time

    wf, _ = run
    before = read_netcdf(wf / RES / "summary.nc")
    (wf / RES / "summary.nc").unlink()
    exe = Path(sys.executable).parent / "snakemake"
    env = local_env()
    log = open(wf / "killed_run.log", "w")
    proc = subprocess.Popen([str(exe), "--cores", "1", "--config", *REDUCED], cwd=wf, env=env,
                            stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    incomplete = wf / ".snakemake" / "incomplete"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not (incomplete.is_dir() and any(incomplete.iterdir())):
        time.sleep(0.05)
    assert incomplete.is_dir() and any(incomplete.iterdir()), (wf / "killed_run.log").read_text()
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert any((wf / ".snakemake" / "locks").iterdir()), "a killed Snakemake leaves its lock"
    # without the recovery the next run refuses to start
    out = snakemake(wf, "--cores", "1", "--config", *REDUCED, check=False)
    assert out.returncode != 0 and "lock" in (out.stdout + out.stderr).lower()
    rec = subprocess.run([sys.executable, "-m", "incline.workflow.recover", str(wf), "--",
                          "--config", *REDUCED], capture_output=True, text=True, env=env)
    assert rec.returncode == 0 and "removed the lock" in rec.stderr, rec.stderr
    snakemake(wf, "--cores", "2", "--rerun-incomplete", "--config", *REDUCED)
    after = read_netcdf(wf / RES / "summary.nc")
    for name in before.data_vars:
        if "wall" in name:
            continue
        assert np.array_equal(before[name].values, after[name].values,
                              equal_nan=before[name].dtype.kind == "f"), name


def _run_costs():
    """benchmarks/run_costs.py as a module (benchmarks/ is not a package)."""
    import importlib.util
    spec = importlib.util.spec_from_file_location(
        "run_costs", Path(__file__).resolve().parents[1] / "benchmarks" / "run_costs.py")
    rc = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(rc)
    return rc


def test_run_costs_add_up_to_the_benchmark_files(run):
    """benchmarks/run_costs.py on the run: its CPU per rule is what runinfo sums from the same
    benchmark files, every preparation job is matched to its layer, and no job is made more
    expensive by the flow_detect-on estimate; a called flowing layer is cut at its call."""
    from incline.workflow import runinfo
    wf, _ = run
    rc = _run_costs()
    rules, layers = rc.costs(wf / RES)
    ref = runinfo.rule_cpu_times(wf / RES / "benchmarks")
    assert set(rules) == set(ref)
    for name, r in rules.items():
        assert r["jobs"] == ref[name]["jobs"]
        assert r["cpu"] == pytest.approx(ref[name]["cpu_time_s"], abs=0.1)
    n_layers = len(list((wf / RES / "layers").rglob("seed*.nc"))) + len(
        list((wf / RES / "alpha_c/layers").rglob("seed*.nc")))
    assert len(layers) == n_layers > 0
    assert {x["outcome"] for x in layers} == {"static", "flowing"}   # 30 deg flows
    for x in layers:
        assert 0.0 <= x["cpu_on"] <= x["cpu"]
        if x["outcome"] == "static" or not math.isfinite(x["called_wall"]):
            assert x["cpu_on"] == x["cpu"]


def test_after_call_of_each_protocol():
    rc = _run_costs()
    base = dict(outcome="flowing", wall=100.0, called_wall=20.0, called_time=50.0, t_end=1000.0,
                t_flow=250.0, from_store=False)
    assert rc.after_call(dict(base, prep="RL")) == 80.0          # one clock from the start
    assert rc.after_call(dict(base, prep="GG")) == 80.0
    # AV: in proportion to simulated time, the flow stage counted unless it came from the store
    assert rc.after_call(dict(base, prep="AV")) == pytest.approx(100.0 * 950.0 / 1250.0)
    assert rc.after_call(dict(base, prep="AV", from_store=True)) == pytest.approx(95.0)
    assert rc.after_call(dict(base, prep="RL", called_wall=math.nan)) == 0.0   # never called
    assert rc.after_call(dict(base, prep="RL", outcome="static")) == 0.0
