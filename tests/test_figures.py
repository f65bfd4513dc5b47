"""Figures and table 1 from a synthetic summary: every file written, non-empty, readable;
the figures read the summary only (no simulation module imported)."""
from __future__ import annotations

import csv
import subprocess
import sys

import numpy as np
import pytest

from incline.figures import FIGURES, make_figures, write_table1
from incline.figures.synthetic import synthetic_summary


@pytest.fixture(scope="module")
def summary():
    return synthetic_summary()


def test_every_figure_png_and_pdf(summary, tmp_path):
    paths = make_figures(summary, tmp_path, dpi=60)
    assert len(paths) == 2 * len(FIGURES)
    for name in FIGURES:
        png, pdf = tmp_path / f"{name}.png", tmp_path / f"{name}.pdf"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5000
        assert pdf.read_bytes()[:5] == b"%PDF-" and pdf.stat().st_size > 2000


def test_figures_survive_missing_data(summary, tmp_path):
    """A scale where nothing was fitted and nothing is static still gives every figure."""
    bare = summary[["layer_outcome", "n_static", "n_flowing"]].copy()
    bare["n_static"][:] = 0
    bare.attrs = {"scale": "empty"}
    paths = make_figures(bare, tmp_path, dpi=50)
    assert all(p.stat().st_size > 0 for p in paths)
    csv_, md, tex = write_table1(bare, tmp_path)
    assert len(list(csv.DictReader(open(csv_)))) == 0
    assert "\\begin{tabular}" in tex.read_text()


def test_table1(summary, tmp_path):
    csv_, md, tex = write_table1(summary, tmp_path)
    rows = list(csv.DictReader(open(csv_)))
    fitted = int(summary["fit_status"].sum())
    assert len(rows) == fitted
    gg0 = next(r for r in rows if r["prep"] == "GG" and float(r["alpha"]) == 0)
    assert np.isclose(float(gg0["G_over_E1"]), float(summary["G_over_E1"].sel(prep="GG", alpha=0)),
                      rtol=1e-5)
    n_gg = int(summary["fit_status"].sel(prep="GG").sum())
    assert md.read_text().count(" | GG | ") == n_gg and "| 0° | GG |" in md.read_text()
    text = tex.read_text()
    assert text.count(r"\\") == fitted + 1 and r"$\nu_{21}$" in text


def test_unknown_figure_name(summary, tmp_path):
    with pytest.raises(ValueError, match="unknown figure"):
        make_figures(summary, tmp_path, only=["fig9"])


def test_figures_read_only_the_summary(tmp_path):
    """From a summary file, the figures import no simulation, response or fit module."""
    path = tmp_path / "summary.nc"
    from incline.io import write_netcdf
    write_netcdf(synthetic_summary(with_profiles=False), path)
    code = (
        "import sys\n"
        "from incline.figures import make_figures\n"
        "from incline.io import read_netcdf\n"
        f"make_figures(read_netcdf({str(path)!r}), {str(tmp_path / 'f')!r}, dpi=40,"
        " only=['fig1_layer', 'fig5_micro'])\n"
        "bad = [m for m in sys.modules if m.split('.')[:2] in (['incline', 'dem'],"
        " ['incline', 'prepare'], ['incline', 'response'], ['incline', 'elastic'],"
        " ['incline', 'micro'])]\n"
        "print('LOADED', bad)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "LOADED []" in out.stdout, out.stdout
    assert (tmp_path / "f" / "fig1_layer.png").stat().st_size > 0


def test_figures_with_a_subset_of_preparations(tmp_path):
    ds = synthetic_summary(preps=("RL", "AV"), alphas=(0.0, 10.0), thetas=(0.0, -60.0))
    paths = make_figures(ds, tmp_path, dpi=40)
    assert all(p.stat().st_size > 0 for p in paths)
