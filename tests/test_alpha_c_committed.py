"""The committed alpha_c study (results/alpha_c/alpha_c_study/, docs/alpha_c.md): its alpha_c,
transitions and phi are what its own layers' outcomes give, docs/alpha_c.md quotes them, and
the figure is made from the committed dataset alone."""
import subprocess
import sys
from pathlib import Path

import numpy as np

from incline.alpha_c_study.collect import scans_of, study_dataset
from incline.alpha_c_study.table import scans as _scans
from incline.datasets import read

REPO = Path(__file__).resolve().parents[1]
STUDY = REPO / "results" / "alpha_c" / "alpha_c_study" / "study.nc"




def test_the_committed_study_is_what_its_layers_give():
    ds = read(STUDY, "AlphaCStudy")
    assert len(_scans(ds)) >= 6
    again = study_dataset(scans_of(ds), reference=ds.attrs["reference"] or None,
                          phi_angles=int(ds.attrs["phi_angles"]))
    for name in ("alpha_c", "transition_width", "alpha_all_static", "phi", "phi_se", "h",
                 "static_fraction", "n_static", "n_runs"):
        np.testing.assert_array_equal(again[name].values, ds[name].values, err_msg=name)
    for v, p in _scans(ds):   # alpha_c lies inside its transition, at 0.25 deg or finer
        r = ds.sel(variant=v, prep=p)
        assert float(r.alpha_all_static) <= float(r.alpha_c) <= float(r.alpha_none_static), (v, p)


def test_docs_quote_the_committed_alpha_c():
    ds = read(STUDY, "AlphaCStudy")
    text = (REPO / "docs" / "alpha_c.md").read_text()
    for v, p in _scans(ds):
        quoted = f"| {v} | {p} | {int(ds.n_grains.sel(variant=v))} |"
        assert quoted in text, (v, p)
        row = text[text.index(quoted):].splitlines()[0]
        assert f"**{float(ds.alpha_c.sel(variant=v, prep=p)):.2f}**" in row, row


def test_docs_hold_the_table_the_committed_dataset_gives():
    # every row and static-count line `incline alpha-c-study-table` writes from study.nc is
    # in docs/alpha_c.md as written
    r = subprocess.run([sys.executable, "-m", "incline.cli", "alpha-c-study-table", str(STUDY)],
                       capture_output=True, text=True, cwd=REPO)
    assert r.returncode == 0, r.stderr
    text = (REPO / "docs" / "alpha_c.md").read_text()
    lines = [x for x in r.stdout.splitlines() if x.startswith(("| ", "- "))]
    ds = read(STUDY, "AlphaCStudy")
    trends = [x for x in lines if x.startswith("- trend ")]
    assert len(lines) == 1 + 2 * len(_scans(ds)) + len(trends)
    assert any(x.startswith("- trend RL ") for x in trends)   # RL at h ~ 8, 12, 24, 48
    missing = [x for x in lines if x not in text]
    assert not missing, missing


def test_the_figure_is_made_from_the_committed_dataset(tmp_path):
    r = subprocess.run([sys.executable, "-m", "incline.cli", "alpha-c-study-figure", str(STUDY),
                        "--outdir", str(tmp_path)], capture_output=True, text=True, cwd=REPO)
    assert r.returncode == 0, r.stderr
    for ext in ("png", "pdf"):
        assert (tmp_path / f"alpha_c_study.{ext}").stat().st_size > 10_000
