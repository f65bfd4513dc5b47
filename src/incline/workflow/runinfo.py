"""The record of one run of the study, ``results/<scale>/run.json``: which code and which
config made the results, when, on what machine, in how much wall time, and the CPU time of
every rule summed from Snakemake's benchmark files (``results/<scale>/benchmarks/<rule>/...``).

``make run`` writes it after Snakemake ends; after a run made some other way:

    python -m incline.workflow.runinfo results/small --scale small --start 2026-12-18T22:09:39Z \
        --end 2026-12-18T23:12:00Z --cores 2 [--config key=value ...] [--out FILE]

The config hash is the SHA-256 of the scale's resolved parameters (the scale merged with the
top-level keys and the ``--config`` overrides, as ``workflow/rules/common.smk`` resolves them,
before the schema's defaults), written as canonical JSON; the resolved parameters are kept in
the record too. The wall time is that of the invocation that ended the run: a run resumed
after a kill counts only its last part (``resumed`` says whether outputs existed before).
"""
from __future__ import annotations

import argparse
import csv
import hashlib
import json
import os
import platform
import subprocess
import sys
from datetime import datetime, timezone
from pathlib import Path

import yaml

from . import settings


def rule_cpu_times(bench_dir: Path) -> dict[str, dict[str, float]]:
    """Per rule (the first folder below ``bench_dir``): number of jobs, summed CPU time
    (``cpu_time`` column, s), summed wall time (``s`` column, s) and the largest
    ``max_rss`` (MB) of Snakemake's benchmark TSV files. A benchmark file of a job that
    was cut (no data row) is not counted."""
    out: dict[str, dict[str, float]] = {}
    for f in sorted(bench_dir.rglob("*.tsv")):
        rule = f.relative_to(bench_dir).parts[0]
        if rule.endswith(".tsv"):
            rule = rule[: -len(".tsv")]
        with open(f, newline="") as fh:
            rows = list(csv.DictReader(fh, delimiter="\t"))
        if not rows:
            continue
        r = out.setdefault(rule, {"jobs": 0, "cpu_time_s": 0.0, "wall_time_s": 0.0,
                                  "max_rss_mb": 0.0})
        for row in rows:
            r["jobs"] += 1
            r["cpu_time_s"] += _number(row.get("cpu_time"))
            r["wall_time_s"] += _number(row.get("s"))
            r["max_rss_mb"] = max(r["max_rss_mb"], _number(row.get("max_rss")))
    for r in out.values():
        r["cpu_time_s"] = round(r["cpu_time_s"], 2)
        r["wall_time_s"] = round(r["wall_time_s"], 2)
    return dict(sorted(out.items()))


def _number(text) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):  # "NA" where psutil could not measure
        return 0.0


def resolved_config(config_file: Path, scale: str, overrides: list[str]) -> dict:
    """The scale's parameters as the workflow resolves them: ``scales[scale]`` merged with
    the top-level keys of ``config_file`` and then ``overrides`` (``key=value``, values read
    as YAML, like ``snakemake --config``)."""
    config = yaml.safe_load(config_file.read_text())
    for item in overrides:
        key, sep, value = item.partition("=")
        if not sep:
            raise ValueError(f"--config {item!r}: give key=value")
        config[key] = settings.typed(yaml.safe_load(value) if value else value)
    if scale not in config.get("scales", {}):
        raise ValueError(f"scale {scale!r}: not in {config_file} (choose one of "
                         f"{sorted(config.get('scales', {}))})")
    top = {k: v for k, v in config.items() if k not in ("scale", "scales")}
    return settings.merge(settings.angles_choice(config["scales"][scale], top,
                                                 f"scales.{scale}"), top)


def config_hash(params: dict) -> str:
    """SHA-256 of ``params`` as canonical JSON (sorted keys, no spaces)."""
    text = json.dumps(params, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def git_commit(repo: Path) -> dict:
    """The checkout's commit and whether tracked files differ from it."""
    def git(*args):
        return subprocess.run(["git", "-C", str(repo), *args], capture_output=True,
                              text=True).stdout.strip()
    commit = git("rev-parse", "HEAD")
    dirty = bool(git("status", "--porcelain", "--untracked-files=no"))
    return {"commit": commit or None, "dirty": dirty if commit else None}


def machine() -> dict:
    """The machine the run used: CPU model, logical cores, memory, OS, Python."""
    cpu = platform.processor() or None
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem_gb = None
    try:
        mem_gb = round(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30, 1)
    except (ValueError, OSError, AttributeError):
        pass
    return {"cpu": cpu, "logical_cores": os.cpu_count(), "memory_gib": mem_gb,
            "os": platform.platform(), "python": platform.python_version()}


def _utc(text: str) -> datetime:
    t = datetime.fromisoformat(text.replace("Z", "+00:00"))
    return t if t.tzinfo else t.replace(tzinfo=timezone.utc)


def run_record(results: Path, scale: str, start: str, end: str, cores: int,
               overrides: list[str], repo: Path, resumed: bool | None = None) -> dict:
    """The run's record (see the module's docstring)."""
    params = resolved_config(repo / "config.yaml", scale, overrides)
    t0, t1 = _utc(start), _utc(end)
    if t1 < t0:
        raise ValueError(f"--end {end} is before --start {start}")
    rules = rule_cpu_times(results / "benchmarks")
    return {
        **git_commit(repo),
        "scale": scale,
        "config_overrides": list(overrides),
        "config_sha256": config_hash(params),
        "config": params,
        "start": t0.strftime("%Y-%m-%dT%H:%M:%SZ"),
        "end": t1.strftime("%Y-%m-%dT%H:%M:%SZ"),
        "wall_time_s": round((t1 - t0).total_seconds(), 1),
        "cores": cores,
        "resumed": resumed,
        "machine": machine(),
        "cpu_time_s_total": round(sum(r["cpu_time_s"] for r in rules.values()), 1),
        "jobs_total": int(sum(r["jobs"] for r in rules.values())),
        "rules": rules,
    }


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m incline.workflow.runinfo",
                                description="write results/<scale>/run.json")
    p.add_argument("results", type=Path, help="the scale's results folder")
    p.add_argument("--scale", required=True)
    p.add_argument("--start", required=True, help="UTC start, ISO 8601")
    p.add_argument("--end", default=None, help="UTC end, ISO 8601 (default: now)")
    p.add_argument("--cores", type=int, required=True, help="the --cores of the run (>= 1)")
    p.add_argument("--config", nargs="*", default=[], metavar="KEY=VALUE",
                   help="the run's snakemake --config overrides other than scale")
    p.add_argument("--resumed", choices=["yes", "no"], default=None,
                   help="whether the run resumed an earlier one's outputs")
    p.add_argument("--repo", type=Path, default=Path("."), help="the checkout (config.yaml)")
    p.add_argument("--out", type=Path, default=None, help="default RESULTS/run.json")
    a = p.parse_args(argv)
    try:
        if a.cores < 1:
            raise ValueError(f"--cores {a.cores}: must be >= 1")
        if not (a.results / "benchmarks").is_dir():
            raise ValueError(f"{a.results}/benchmarks: no such folder (has the study run?)")
        end = a.end or datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
        overrides = [c for c in a.config if not c.startswith("scale=")]
        rec = run_record(a.results, a.scale, a.start, end, a.cores, overrides, a.repo,
                         None if a.resumed is None else a.resumed == "yes")
    except ValueError as exc:
        print(f"runinfo: {exc}", file=sys.stderr)
        return 2
    out = a.out or a.results / "run.json"
    tmp = out.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(rec, indent=1) + "\n")
    os.replace(tmp, out)
    print(f"{out}: {rec['jobs_total']} jobs, {rec['cpu_time_s_total']:.0f} s CPU, "
          f"{rec['wall_time_s']:.0f} s wall on {a.cores} cores")
    return 0


if __name__ == "__main__":
    sys.exit(main())
