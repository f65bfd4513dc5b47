"""The Snakemake workflow: the smoke DAG in dry-run, config validation errors, lint,
parameter overrides and rerun triggers, in a temporary copy of the workflow (so that no
result of the checkout is read or written)."""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from required import missing

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = Path(sys.executable).parent / "snakemake"


@pytest.fixture(autouse=True, scope="module")
def snakemake_installed():
    if not SNAKEMAKE.exists():
        missing("snakemake", f"snakemake is not installed beside {sys.executable}")


def copy_workflow(dest: Path) -> Path:
    for name in ("Snakefile", "config.yaml"):
        shutil.copy(ROOT / name, dest / name)
    shutil.copytree(ROOT / "workflow", dest / "workflow",
                    ignore=shutil.ignore_patterns("__pycache__"))
    return dest


def local_env(tmp: Path | None = None) -> dict:
    """The environment of a local (not SLURM) Snakemake run: the venv's bin first on PATH,
    then a stand-in ``scontrol`` that fails at once. Snakemake's SLURM executor plugin runs
    ``scontrol show config`` when it is imported, at every start, with a 10 s timeout; on a
    machine with SLURM's client installed and no controller running (CI once tests/slurm/ has
    stopped its cluster) each start waits ~9 s for it. The local runs here do not use SLURM
    (tests/test_slurm.py does, with its own environment)."""
    shim = Path(tmp or ROOT / ".pytest_cache") / "no-slurm-bin"
    scontrol = shim / "scontrol"
    if not scontrol.exists():
        shim.mkdir(parents=True, exist_ok=True)
        scontrol.write_text("#!/bin/sh\necho 'no SLURM controller in local tests' >&2\nexit 1\n")
        scontrol.chmod(0o755)
    path = os.pathsep.join([str(SNAKEMAKE.parent), str(shim), os.environ.get("PATH", "")])
    return dict(os.environ, PATH=path)


def snakemake(where: Path, *args, check=True):
    env = local_env()
    out = subprocess.run([str(SNAKEMAKE), *args], cwd=where, capture_output=True, text=True,
                         env=env, timeout=600)
    if check and out.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed:\n{out.stdout}\n{out.stderr}")
    return out


def job_counts(text: str) -> dict:
    counts = {}
    block = text.split("Job stats:", 1)[1] if "Job stats:" in text else ""
    for line in block.splitlines()[3:]:
        m = re.match(r"^(\w+)\s+(\d+)$", line.strip())
        if not m:
            break
        counts[m.group(1)] = int(m.group(2))
    return counts


@pytest.fixture(scope="module")
def wf(tmp_path_factory):
    return copy_workflow(tmp_path_factory.mktemp("wf"))


def test_smoke_dag_dry_run(wf):
    out = snakemake(wf, "-n", "--cores", "2", "--quiet", "rules")
    counts = job_counts(out.stdout + out.stderr)
    # 3 preparations x 2 angles x 1 seed; the alpha_c scan's round 0: 3 x 2 angles x 2
    # seeds (the later rounds wait for its checkpoint)
    assert counts["prepare"] == 6
    assert counts["micro"] == 6
    assert counts["micro_aggregate"] == 6
    assert counts["prepare_scan"] == 12
    assert counts["alpha_c_round"] == 3
    assert counts["alpha_c"] == 3
    for rule in ("outcomes", "collect", "figures", "table1", "all"):
        assert counts[rule] == 1, rule
    # respond / profiles / fit depend on the outcomes checkpoint
    assert "respond" not in counts


@pytest.mark.parametrize("override, message", [
    ("scale=huge", "unknown scale 'huge'"),
    ("preps=[GG,XX]", "'XX' is not one of"),
    ("alphas=[0,45]", "45"),
    ("alphas=[-1]", "-1"),
    ("n_grains=30", "n_grains"),
    ("mu=-0.1", "-0.1"),
    ("thetas=[]", "thetas"),
    ("frobnicate=1", "frobnicate"),
    ("thetas=[0,120]", "120"),
    ("prepare_options={bogus: 1}", "unknown option(s) ['bogus']"),
    ("prepare_options={gg_scheme: fastest}", "gg_scheme"),
    ("load_batch=0", "load_batch"),
    # NaN passes every range written as a comparison: refused by name
    ("thetas=[.nan]", "thetas[0] = nan: must be a finite number"),
    ("alpha_c={alphas: [14, .nan]}", "alpha_c.alphas[1] = nan"),
    # the preparation's own checks, before any job (not at run time)
    ("max_time=1", "max_time = 1.0 is outside the allowed range"),
    ("alpha_c={max_time: 5}", "alpha_c: prepare: max_time"),
    # the fit's options, parsed by `incline fit`'s own parser
    ("fit_options={map_size: abc}", "fit_options: argument --map-size: 'abc' is not an integer"),
    ("fit_options={map_size: 2}", "fit_options: argument --map-size: '2' is outside the allowed"),
    ("fit_options={bogus: 1}", "fit_options: unrecognized arguments: --bogus 1"),
    # scale names become paths and shell words
    ("scale=$(touch pwned)", "scale name '$(touch pwned)'"),
    ("scale=a b", "scale name 'a b'"),
])
def test_bad_config_stops_before_any_job(wf, override, message):
    out = snakemake(wf, "-n", "--cores", "1", "--config", override, check=False)
    text = out.stdout + out.stderr
    assert out.returncode != 0, text
    assert message in text, text
    assert "Job stats" not in text


def test_no_config_value_reaches_the_shell_unquoted(wf):
    """A string option holding shell syntax is one quoted word in every job's command: the
    dry run prints the command, and running its text through the shell would not execute
    it."""
    import shlex

    evil = "$(touch pwned)"
    out = snakemake(wf, "-n", "-p", "--cores", "1", "--config",
                    f"prepare_options={{size_dist: '{evil}'}}", check=False)
    text = out.stdout + out.stderr
    assert not (wf / "pwned").exists()
    lines = [ln for ln in text.splitlines() if "incline prepare" in ln]
    if lines:  # the value got past the preparation's own check: it must be quoted
        assert all(shlex.quote(evil) in ln for ln in lines), lines
    else:      # or it was refused by name before any job
        assert out.returncode != 0 and f"{evil!r}" in text and "Job stats" not in text, text


def test_alphas_mapping_must_cover_preps(wf):
    out = snakemake(wf, "-n", "--cores", "1", "--config", "alphas={GG: [0]}", check=False)
    assert out.returncode != 0
    assert "gives no angles for preparation" in out.stdout + out.stderr


def test_overrides_reach_the_commands(wf):
    out = snakemake(wf, "-n", "-p", "--cores", "1", "--config", "n_grains=300", "mu=0.3",
                    "alphas=[0,5,10]", "seeds=[0,1]", "prepare_options={gg_scheme: full}")
    text = out.stdout
    counts = job_counts(text + out.stderr)
    assert counts["prepare"] == 3 * 3 * 2
    assert "--n-grains 300" in text and "--mu 0.3" in text and "--gg-scheme full" in text


def test_paper_and_small_scales_resolve(wf):
    out = snakemake(wf, "-n", "--cores", "2", "--quiet", "rules", "--config", "scale=small")
    assert job_counts(out.stdout + out.stderr)["prepare"] == 3 * 6 * 4
    # scale=paper's angles are fractions of alpha_c: its layers wait for the scan, whose
    # round 0 is each bracket (2 angles) x 4 seeds
    out = snakemake(wf, "-n", "--cores", "2", "--quiet", "rules", "--config", "scale=paper")
    counts = job_counts(out.stdout + out.stderr)
    assert "prepare" not in counts and counts["prepare_scan"] == 3 * 2 * 4


def test_lint_is_clean(wf):
    out = snakemake(wf, "--lint", check=False)
    assert "Congratulations" in out.stdout + out.stderr, out.stdout + out.stderr


def test_every_command_of_the_dry_run_parses(wf):
    """Each job's `incline` command line is accepted by the incline parser (option names of
    the rules and of the modules' command lines agree)."""
    import shlex

    from incline.cli import build_parser

    out = snakemake(wf, "-n", "-p", "--cores", "1", "--config", "prepare_options={gg_scheme: full}")
    commands = [line.split("incline ", 1)[1].split(" > ", 1)[0]
                for line in out.stdout.splitlines() if "incline " in line and " > " in line]
    assert {c.split()[0] for c in commands} >= {"prepare", "micro", "micro-aggregate",
                                               "alpha-c", "outcomes"}
    parser = build_parser()
    for c in commands:
        parser.parse_args(shlex.split(c.replace("{", "").replace("}", "")))


def _rule_blocks():
    """(file, rule name, text of its block) for every rule and checkpoint of the workflow."""
    for path in [ROOT / "Snakefile", *sorted((ROOT / "workflow" / "rules").glob("*.smk"))]:
        for block in re.split(r"\n(?=(?:rule|checkpoint) )", path.read_text()):
            m = re.match(r"(?:rule|checkpoint) (\w+):", block)
            if m:
                yield path.name, m.group(1), block


def test_every_job_rule_declares_log_benchmark_threads_resources():
    """The workflow's convention: a rule that runs a command declares where its log and its
    benchmark go (so a run's CPU per rule, results/<scale>/run.json, counts every job), its
    threads and its resources; only target rules (no shell, script or run) are exempt."""
    job_rules, missing_keys = 0, []
    for fname, name, block in _rule_blocks():
        if not re.search(r"^\s+(shell|script|run):", block, re.M):
            continue
        job_rules += 1
        for key in ("log", "benchmark", "threads", "resources"):
            if not re.search(rf"^\s+{key}:", block, re.M):
                missing_keys.append(f"{fname}: rule {name} has no {key}:")
    assert job_rules >= 20
    assert not missing_keys, "\n".join(missing_keys)
