"""The run record results/<scale>/run.json (incline.workflow.runinfo): CPU time summed per
rule from Snakemake benchmark files, the config hash of the resolved scale, bad input."""
import json
from pathlib import Path

import pytest

from incline.workflow import runinfo

REPO = Path(__file__).resolve().parents[1]
HEADER = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"


def _bench(path: Path, s, rss, cpu):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(HEADER + f"{s}\t0:00:01\t{rss}\t1\t1\t1\t0\t0\t90\t{cpu}\n")


def test_cpu_time_summed_per_rule(tmp_path):
    b = tmp_path / "benchmarks"
    _bench(b / "prepare" / "GG" / "alpha0" / "seed0.tsv", 10.0, 100.0, 9.5)
    _bench(b / "prepare" / "RL" / "alpha5" / "seed1.tsv", 4.0, 300.0, 3.25)
    _bench(b / "collect.tsv", 2.0, 50.0, "NA")
    (b / "respond").mkdir()
    (b / "respond" / "cut.tsv").write_text(HEADER)  # a job that was cut: no row
    r = runinfo.rule_cpu_times(b)
    assert r["prepare"] == {"jobs": 2, "cpu_time_s": 12.75, "wall_time_s": 14.0,
                            "max_rss_mb": 300.0}
    assert r["collect"]["jobs"] == 1 and r["collect"]["cpu_time_s"] == 0.0
    assert "respond" not in r


def test_resolved_config_follows_overrides():
    base = runinfo.resolved_config(REPO / "config.yaml", "small", [])
    assert base["n_grains"] == 1600  # the scale's value
    over = runinfo.resolved_config(REPO / "config.yaml", "small",
                                   ["n_grains=400", "alpha_fractions=[0, 0.5]"])
    assert over["n_grains"] == 400
    assert over["alpha_fractions"] == [0, 0.5] and "alphas" not in over
    assert runinfo.config_hash(base) != runinfo.config_hash(over)
    assert runinfo.config_hash(base) == runinfo.config_hash(
        runinfo.resolved_config(REPO / "config.yaml", "small", []))
    with pytest.raises(ValueError, match="scale 'huge'"):
        runinfo.resolved_config(REPO / "config.yaml", "huge", [])


def test_record_written(tmp_path, capsys):
    res = tmp_path / "small"
    _bench(res / "benchmarks" / "fit" / "GG" / "alpha0.tsv", 3.0, 80.0, 2.5)
    rc = runinfo.main([str(res), "--scale", "small", "--start", "2026-12-18T22:00:00Z",
                       "--end", "2026-12-18T23:01:30Z", "--cores", "2", "--repo", str(REPO),
                       "--resumed", "no"])
    assert rc == 0
    rec = json.loads((res / "run.json").read_text())
    assert rec["wall_time_s"] == 3690.0 and rec["cores"] == 2 and rec["resumed"] is False
    assert rec["rules"]["fit"]["cpu_time_s"] == 2.5 and rec["jobs_total"] == 1
    assert len(rec["commit"]) == 40 and rec["config"]["n_grains"] == 1600
    assert rec["machine"]["logical_cores"] >= 1


@pytest.mark.parametrize("args, field", [
    (["--cores", "0"], "--cores 0"),
    (["--cores", "2", "--end", "2026-12-18T21:00:00Z"], "before --start"),
    (["--cores", "2", "--config", "n_grains"], "key=value"),
])
def test_bad_input(tmp_path, capsys, args, field):
    res = tmp_path / "small"
    (res / "benchmarks").mkdir(parents=True)
    rc = runinfo.main([str(res), "--scale", "small", "--start", "2026-12-18T22:00:00Z",
                       "--repo", str(REPO), *args])
    assert rc == 2 and field in capsys.readouterr().err
    assert not (res / "run.json").exists()


def test_no_benchmarks_refused(tmp_path, capsys):
    rc = runinfo.main([str(tmp_path), "--scale", "small", "--start", "2026-12-18T22:00:00Z",
                       "--cores", "2", "--repo", str(REPO)])
    assert rc == 2 and "has the study run" in capsys.readouterr().err
