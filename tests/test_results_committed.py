"""The committed results (results/<scale>/, docs/results.md): every figure and table 1 are
regenerated from the committed summary alone (what `make figures` runs), the table and the
findings equal the committed ones, and run.json records the config these results were made
with (a change of the scale's config without a new run fails here)."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from incline.workflow import runinfo

REPO = Path(__file__).resolve().parents[1]
COMMITTED = ["small"]  # scales whose results are in the repository (docs/results.md)
TEXT_OUTPUTS = ["table1.csv", "table1.md", "table1.tex", "findings.md"]


def _incline(*args):
    return subprocess.run([sys.executable, "-m", "incline.cli", *map(str, args)],
                          capture_output=True, text=True, cwd=REPO)


@pytest.mark.parametrize("scale", COMMITTED)
def test_figures_and_table_regenerate_from_the_summary(scale, tmp_path):
    res = REPO / "results" / scale
    assert (res / "summary.nc").is_file()
    r = _incline("figures", res / "summary.nc", "--outdir", tmp_path)
    assert r.returncode == 0, r.stderr
    r = _incline("table", res / "summary.nc", "--outdir", tmp_path)
    assert r.returncode == 0, r.stderr
    committed = sorted(p.name for p in (res / "figures").iterdir())
    made = sorted(p.name for p in tmp_path.iterdir())
    assert made == committed
    for name in TEXT_OUTPUTS:  # the numbers, to the byte
        assert (tmp_path / name).read_text() == (res / "figures" / name).read_text(), name
    for name in made:  # the pictures: not byte-stable across matplotlib versions, but made
        if name.endswith((".png", ".pdf")):
            assert (tmp_path / name).stat().st_size > 10_000, name


@pytest.mark.parametrize("scale", COMMITTED)
def test_run_record_matches_the_config(scale):
    rec = json.loads((REPO / "results" / scale / "run.json").read_text())
    params = runinfo.resolved_config(REPO / "config.yaml", scale, rec["config_overrides"])
    assert rec["config_sha256"] == runinfo.config_hash(params), (
        f"config.yaml's scale {scale!r} changed since results/{scale} was made: rerun it")
    assert rec["scale"] == scale and len(rec["commit"]) == 40
    assert rec["wall_time_s"] > 0 and rec["cores"] >= 1
    assert rec["rules"]["prepare"]["jobs"] > 0
    assert rec["cpu_time_s_total"] == pytest.approx(
        sum(r["cpu_time_s"] for r in rec["rules"].values()), abs=0.2)
