"""The workflow on a real SLURM cluster, through Snakemake's SLURM executor and the profile
workflow/profiles/slurm: a one-node cluster with accounting is started on this machine from
Debian's packages (tests/slurm/setup.sh) and stopped at the end (tests/slurm/stop.sh).

A reduced smoke config keeps the DAG two levels deep (one layer, then its two load batches,
which the profile groups into one SLURM job), since the executor's status polling costs
seconds per level.  Checked: the jobs are in `sacct` under the run's id, with their rules,
account and partition, and completed; the numbers equal those of a local run of the same
config; a job made to fail is reported failed by SLURM and Snakemake, which exits non-zero; a
rerun submits only what is missing.

Where the cluster cannot be run (not root, no apt-get, packages not installable, a foreign
/etc/slurm config) the tests skip, except under CI (or INCLINE_REQUIRE_SLURM=1), where they
fail: CI has root and Debian's packages, so a skip there would hide a broken cluster test.
"""
from __future__ import annotations

import fcntl
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

ROOT = Path(__file__).resolve().parents[1]
SETUP = ROOT / "tests" / "slurm" / "setup.sh"
STOP = ROOT / "tests" / "slurm" / "stop.sh"
PROFILE = ROOT / "workflow" / "profiles" / "slurm"
SNAKEMAKE = Path(sys.executable).parent / "snakemake"
STATE = Path(os.environ.get("INCLINE_SLURM_DIR", "/var/lib/incline-slurm"))

pytestmark = pytest.mark.slurm

# one layer (RL, alpha 0, seed 0 or 1) of 60 grains and its two load points, one per batch
REDUCED = [
    "preps=[RL]", "alphas=[0]", "n_grains=60", "aspect=0.5", "max_time=100",
    "n_loads=2", "load_batch=1", "thetas=[0,-60]", "coarse_graining_w=2.0",
]
RES = "results/smoke"
# the SLURM comment of a group job of the profile's group of response and micro jobs
GROUP = "rule_per_layer"
ACCOUNT, PARTITION = "incline", "debug"
# the snakemake call's own time limit: a hung status check must not eat CI's time
SNAKEMAKE_TIMEOUT = 240


def derived_resources():
    """The resources the workflow derives for the reduced config (workflow/resources.yaml)."""
    import yaml
    from incline.workflow import resources
    P = yaml.safe_load((ROOT / "config.yaml").read_text())["scales"]["smoke"]
    P.update({k: yaml.safe_load(v) for k, v in (item.split("=", 1) for item in REDUCED)})
    return resources.predict(resources.load(ROOT / "workflow" / "resources.yaml"), P)


def slurm_time(minutes):
    return f"{minutes // 60:02d}:{minutes % 60:02d}:00"


def layer(seed):
    return f"{RES}/layers/RL/alpha0/seed{seed}.nc"


def responses(seed):
    return [f"{RES}/response/RL/alpha0/seed{seed}/batch{b}.nc" for b in (0, 1)]


def _require() -> bool:
    flag = os.environ.get("INCLINE_REQUIRE_SLURM")
    if flag is not None:
        return flag not in ("", "0", "false", "no")
    return bool(os.environ.get("CI"))


def _unavailable(reason: str):
    if _require():
        pytest.fail(f"SLURM cluster required here (CI or INCLINE_REQUIRE_SLURM) but {reason}")
    pytest.skip(reason)


def _alive(name: str) -> bool:
    pid_file = STATE / "pids" / f"{name}.pid"
    try:
        os.kill(int(pid_file.read_text()), 0)
    except (OSError, ValueError):
        return False
    return True


@pytest.fixture(scope="module")
def cluster():
    if not SNAKEMAKE.exists():
        _unavailable("snakemake is not installed in this environment")
    if os.geteuid() != 0:
        _unavailable("starting a SLURM cluster needs root")
    if shutil.which("apt-get") is None and shutil.which("slurmctld") is None:
        _unavailable("neither SLURM nor apt-get (to install it) is available")
    # one test session at a time on the machine's one cluster (another checkout's `make test`
    # would otherwise stop it under this one)
    STATE.parent.mkdir(parents=True, exist_ok=True)
    lock = open(STATE.parent / "incline-slurm.lock", "w")
    fcntl.flock(lock, fcntl.LOCK_EX)
    was_running = _alive("slurmctld")
    try:
        t0 = time.monotonic()
        out = subprocess.run(["bash", str(SETUP)], capture_output=True, text=True, timeout=900)
        if out.returncode == 3:
            _unavailable(out.stderr.strip().splitlines()[-1])
        if out.returncode != 0:
            said = "\n".join(l for l in out.stderr.splitlines() if l.startswith("slurm setup:"))
            pytest.fail(f"tests/slurm/setup.sh failed ({out.returncode}):\n{said}\n"
                        f"...\n{out.stderr[-3000:]}")
        print(f"SLURM cluster up in {time.monotonic() - t0:.1f} s")
        yield
    finally:
        if not was_running:  # leave a cluster started by hand before the tests as it was
            subprocess.run(["bash", str(STOP)], timeout=120)
        lock.close()


def copy_workflow(dest: Path) -> Path:
    dest.mkdir(parents=True, exist_ok=True)
    for name in ("Snakefile", "config.yaml"):
        shutil.copy(ROOT / name, dest / name)
    shutil.copytree(ROOT / "workflow", dest / "workflow",
                    ignore=shutil.ignore_patterns("__pycache__"))
    return dest


def run_snakemake(where: Path, *args, slurm=True, seeds=(0,), extra_config=()):
    cmd = [str(SNAKEMAKE)]
    if slurm:
        # the documented command (docs/cluster.md), with short status polls for the test
        cmd += ["--workflow-profile", str(PROFILE),
                "--default-resources", f"slurm_account={ACCOUNT}", f"slurm_partition={PARTITION}",
                "--slurm-init-seconds-before-status-checks", "2",
                "--seconds-between-status-checks", "1"]
    else:
        cmd += ["--cores", "2"]
    seed_list = ",".join(str(s) for s in seeds)
    cmd += ["--config", *REDUCED, f"seeds=[{seed_list}]", *extra_config, "--", *args]
    env = dict(os.environ, PATH=f"{SNAKEMAKE.parent}{os.pathsep}{os.environ.get('PATH', '')}")
    t0 = time.monotonic()
    out = subprocess.run(["timeout", "-k", "15", str(SNAKEMAKE_TIMEOUT), *cmd], cwd=where,
                         capture_output=True, text=True, env=env)
    out.seconds = time.monotonic() - t0
    out.text = out.stdout + out.stderr
    assert out.returncode not in (124, 137), f"snakemake timed out:\n{out.text[-6000:]}"
    print(f"snakemake ({'slurm' if slurm else 'local'}) {' '.join(args)}: "
          f"exit {out.returncode} in {out.seconds:.1f} s")
    return out


def run_id(out) -> str:
    m = re.search(r"SLURM run ID: (\S+)", out.text)
    assert m, f"no SLURM run ID in the output:\n{out.text[-4000:]}"
    return m.group(1)


def sacct_jobs(name: str) -> list[dict]:
    """The allocations (not steps) of one Snakemake run: the plugin names its jobs by run id."""
    fields = ["JobID", "JobName", "Comment", "State", "ExitCode", "Account", "Partition",
              "AllocCPUS", "ReqMem", "Timelimit"]
    out = subprocess.run(["sacct", "-X", "-n", "-P", "-S", "2020-01-01", "--name", name,
                          "-o", ",".join(fields)],
                         capture_output=True, text=True, check=True, timeout=60)
    return [dict(zip(fields, line.split("|"))) for line in out.stdout.splitlines() if line]


def assert_same_numbers(a: Path, b: Path):
    """The data variables and coordinates of two netCDF files are equal; attributes
    (provenance: creation time, paths, host) are not compared."""
    with xr.open_dataset(a) as da, xr.open_dataset(b) as db:
        assert sorted(da.data_vars) == sorted(db.data_vars), (a, b)
        assert da.data_vars, f"{a} has no data variables"
        for name in da.data_vars:
            x, y = da[name].values, db[name].values
            assert x.shape == y.shape, (name, x.shape, y.shape)
            if np.issubdtype(x.dtype, np.number):
                np.testing.assert_array_equal(x, y, err_msg=f"{a.name}: {name}")
            else:
                assert (x == y).all(), (a.name, name)
        xr.testing.assert_equal(da, db)  # coordinates too; attributes are not compared


@pytest.fixture(scope="module")
def first_run(cluster, tmp_path_factory):
    wf = copy_workflow(tmp_path_factory.mktemp("slurm"))
    out = run_snakemake(wf, *responses(0))
    assert out.returncode == 0, out.text[-8000:]
    return wf, out


def test_jobs_went_through_slurm(first_run):
    _, out = first_run
    jobs = sacct_jobs(run_id(out))
    assert len(jobs) == 2, jobs  # the layer; its two load batches grouped into one job
    by_comment = {GROUP if j["Comment"].startswith(GROUP) else j["Comment"]: j for j in jobs}
    assert set(by_comment) == {"rule_prepare_wildcards_RL_0_0", GROUP}, jobs
    for j in jobs:
        assert j["State"] == "COMPLETED" and j["ExitCode"] == "0:0", j
        assert (j["Account"], j["Partition"]) == (ACCOUNT, PARTITION), j
    # the profile runs a group's jobs one after the other on one CPU: runtimes add up
    # and the requests are the ones the workflow derives from the cost models
    want = derived_resources()
    group = by_comment[GROUP]
    assert group["AllocCPUS"] == "1", group
    assert group["Timelimit"] == slurm_time(2 * want["respond"]["runtime"]), group
    prep = by_comment["rule_prepare_wildcards_RL_0_0"]
    rl = want["prepare"]["RL"]
    assert prep["Timelimit"] == slurm_time(rl["runtime"]), prep
    assert prep["ReqMem"] == f"{rl['mem_mb']}M", prep
    assert "Finished jobid" in out.text and "3 of 3 steps (100%) done" in out.text


def test_results_equal_a_local_run(first_run, tmp_path_factory):
    wf, _ = first_run
    local = copy_workflow(tmp_path_factory.mktemp("local"))
    out = run_snakemake(local, *responses(0), slurm=False)
    assert out.returncode == 0, out.text[-8000:]
    assert "SLURM run ID" not in out.text
    for f in [layer(0), *responses(0)]:
        assert_same_numbers(wf / f, local / f)


def test_failed_job_is_reported_and_rerun_submits_only_what_is_missing(first_run):
    wf, _ = first_run
    done = {f: (wf / f).stat().st_mtime_ns for f in [layer(0), *responses(0)]}

    # a layer made unreadable: its response jobs fail on it (the config is checked before
    # any job runs, so a bad config cannot make a job fail)
    (wf / layer(1)).parent.mkdir(parents=True, exist_ok=True)
    (wf / layer(1)).write_bytes(b"not a netCDF file\n")
    bad = run_snakemake(wf, *responses(1), seeds=(0, 1))
    assert bad.returncode != 0, bad.text[-6000:]
    assert "Error in rule respond" in bad.text, bad.text[-6000:]
    jobs = sacct_jobs(run_id(bad))
    assert len(jobs) == 1 and jobs[0]["Comment"].startswith(GROUP), jobs
    assert jobs[0]["State"] == "FAILED", jobs
    # Snakemake names the failed group and points at that SLURM job's log
    assert re.search(r"message: Error in group per_layer\s*\n\s*log: \S*/group_per_layer\S*/"
                     rf"{jobs[0]['JobID']}\.log", bad.text), bad.text[-6000:]
    assert not any((wf / f).exists() for f in responses(1))
    (wf / layer(1)).unlink()

    # the rerun asks for both layers' responses and submits seed 1's jobs only
    again = run_snakemake(wf, *responses(0), *responses(1), seeds=(0, 1))
    assert again.returncode == 0, again.text[-8000:]
    jobs = sacct_jobs(run_id(again))
    assert sorted(GROUP if j["Comment"].startswith(GROUP) else j["Comment"] for j in jobs) == [
        "rule_per_layer", "rule_prepare_wildcards_RL_0_1"], jobs
    assert all(j["State"] == "COMPLETED" for j in jobs), jobs
    assert re.search(r"prepare\s+1\s*\n\s*respond\s+2\s*\n\s*total\s+3", again.text), \
        again.text[:4000]
    for f, mtime in done.items():
        assert (wf / f).stat().st_mtime_ns == mtime, f"{f} was recomputed"
    # what the rerun wrote is seed 1's layer and its two load batches
    lay = xr.load_dataset(wf / layer(1))
    assert (lay.attrs["prep"], float(lay.attrs["alpha"]), int(lay.attrs["seed"])) == ("RL", 0.0, 1)
    assert lay.attrs["outcome"] == "static", lay.attrs["outcome"]
    from incline.response.loads import choose_load_grains
    batches = [xr.load_dataset(wf / f) for f in responses(1)]
    got = np.concatenate([b["load_grain"].values for b in batches])
    np.testing.assert_array_equal(got, choose_load_grains(lay, 2, 1))
    for b in batches:    # the substrate carries the overload: the response sum rules
        th = np.radians(b["theta"])
        assert float(abs(b["sum_nn"] - np.cos(th)).max()) < 0.01, b["sum_nn"].values
        assert float(abs(b["sum_tn"] - np.sin(th)).max()) < 0.01, b["sum_tn"].values
