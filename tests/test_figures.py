"""Figures and table 1 from a synthetic summary: each figure draws the summary's numbers (the
lines and points of its panels are the summary's values, with the expected panels and axis
labels), the files are pictures of the drawn figure (PNG decoded at the figure's size, not
blank; PDF pages), the table's numbers are the summary's, missing data gives every file, and
the figures read the summary only (no simulation module imported)."""
from __future__ import annotations

import csv
import subprocess
import sys

import matplotlib.image as mpimg
import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.collections import LineCollection, PatchCollection

from incline.figures import FIGURES, make_figures, write_table1
from incline.figures._common import NAMES, spread, static_alphas
from incline.figures.synthetic import synthetic_summary


@pytest.fixture(scope="module")
def summary():
    return synthetic_summary()


@pytest.fixture
def draw(summary):
    """Draw one figure of the synthetic summary; closed after the test."""
    figs = []

    def _draw(name, ds=None):
        figs.append(FIGURES[name](summary if ds is None else ds))
        return figs[-1]
    yield _draw
    for f in figs:
        plt.close(f)


def line_data(ax):
    """(x, y) arrays of the lines of an axes (errorbar data lines included)."""
    return [(np.asarray(ln.get_xdata(), float), np.asarray(ln.get_ydata(), float))
            for ln in ax.get_lines()]


def has_line(ax, x, y):
    return any(a.shape == np.shape(x) and np.array_equal(a, x) and np.array_equal(b, y)
               for a, b in line_data(ax))


def test_fig1_draws_the_snapshot_layer_and_its_profiles(summary, draw):
    fig = draw("fig1_layer")
    ax, ax2, ax3 = fig.axes[:3]
    circles = [c for c in ax.collections if isinstance(c, PatchCollection)]
    assert len(circles) == 1
    assert len(circles[0].get_paths()) == int(np.isfinite(summary["snap_x"].values).sum())
    assert len([c for c in ax.collections if isinstance(c, LineCollection)]) == 1  # force chains
    assert ax.get_xlabel().startswith("x (along the slope") and ax.get_ylabel() == "y / ⟨d⟩"
    assert ax.get_title(loc="left").startswith("GG layer at α = 0° (seed 0)")
    (phi_x, _), = line_data(ax2)
    (z_x, _), = line_data(ax3)
    np.testing.assert_array_equal(phi_x, summary["snap_phi_profile"].values)
    np.testing.assert_array_equal(z_x, summary["snap_Z_profile"].values)
    assert ax2.get_xlabel() == "φ(n)" and ax3.get_xlabel() == "Z(n)"


def test_fig2_draws_the_fitted_profiles(summary, draw):
    fig = draw("fig2_profiles")
    panels = fig.axes
    assert len(panels) == 3
    t = summary["t"].values
    # (a) the smallest alpha at theta 0, (b) at theta -60, (c) the largest fitted alpha at -60
    for ax, theta, pick in zip(panels, (0.0, -60.0, -60.0), (0, 0, -1)):
        assert ax.get_xlabel() == "t / h"
        assert ax.get_title().endswith(f"θ = {theta:g}°")
        for p in ("GG", "RL", "AV"):
            st = summary["fit_status"].sel(prep=p).values
            a = summary["alpha"].values[st == 1][pick]
            for comp in ("nn", "tn"):
                fit = summary["sigma_fit"].sel(prep=p, alpha=a, theta=theta, component=comp)
                assert has_line(ax, t, fit.values), (theta, p, a, comp)
        labels = [tx.get_text() for tx in ax.get_legend().get_texts()]
        assert len(labels) == 3 and labels[0].startswith("GG, α = ")
    assert "bottom stress" in panels[0].get_ylabel()


def test_fig3_draws_delta_of_tau(summary, draw):
    fig = draw("fig3_fitting")
    bx = fig.axes[1]
    tau = summary["tau_grid"].values
    gg = [float(a) for a, s in zip(summary["alpha"].values,
                                   summary["fit_status"].sel(prep="GG").values) if s == 1]
    shown = spread(gg, 4)
    curves = [(x, y) for x, y in line_data(bx) if x.size == tau.size]
    assert len(curves) == len(shown)
    for (x, y), a in zip(curves, shown):
        np.testing.assert_array_equal(x, tau)
        np.testing.assert_array_equal(y, summary["Delta_tau"].sel(prep="GG", alpha=a).values)
    # the best-tau stars sit at the fitted tau
    stars = sorted(float(ln.get_xdata()[0]) for ln in bx.get_lines() if ln.get_marker() == "*")
    assert stars == sorted(float(summary["tau"].sel(prep="GG", alpha=a)) for a in shown)
    assert bx.get_xlabel() == "orthotropic angle τ (deg)"
    best = float(summary["tau"].sel(prep="GG", alpha=gg[-1]))
    assert f"τ = {best:.0f}°" in fig.axes[0].get_title()


def test_fig4_draws_the_moduli_against_alpha_over_alpha_c(summary, draw):
    fig = draw("fig4_moduli")
    ax_g, ax_e = fig.axes[:2]
    assert (ax_g.get_ylabel(), ax_e.get_ylabel()) == ("G / E1", "E2 / E1")
    assert ax_g.get_xlabel() == "α / α_c"
    ac = float(np.nanmean(summary["alpha_c"].values))       # RL has none: the others' mean
    for p in ("GG", "RL", "AV"):
        st = summary["fit_status"].sel(prep=p).values
        al = summary["alpha"].values[st == 1]
        ac_p = float(summary["alpha_c"].sel(prep=p))
        x = al / (ac_p if np.isfinite(ac_p) else ac)
        for ax, name in ((ax_g, "G_over_E1"), (ax_e, "E2_over_E1")):
            assert has_line(ax, x, summary[name].sel(prep=p, alpha=al).values), (p, name)
    assert len(ax_g.get_legend().get_texts()) == 3


def test_fig5_has_a_row_per_preparation_with_its_numbers(summary, draw):
    fig = draw("fig5_micro")
    P = [str(p) for p in summary["prep"].values]
    titles = [ax.get_title() for ax in fig.axes]
    assert sum(t.startswith("(a)") for t in titles) == len(P)
    assert sum(t.startswith("(b)") for t in titles) == len(P)
    assert sum(t.startswith("(c)") for t in titles) == len(P)
    for p in P:
        ax = next(a for a in fig.axes if a.get_title() == f"(a) {NAMES[p]}")
        al = static_alphas(summary, p)
        assert has_line(ax, np.array(al), summary["Z"].sel(prep=p, alpha=al).values), p
        assert has_line(ax, np.array(al), summary["Z_star"].sel(prep=p, alpha=al).values), p
    assert sum(ax.name == "polar" for ax in fig.axes) == len(P)


def test_fig6_draws_the_mobilisation_pdfs_and_the_sliding_contacts(summary, draw):
    fig = draw("fig6_mobilisation")
    pdf_a, pdf_b = fig.axes[0], fig.axes[1]
    m = summary["mobilisation"].values
    for ax, p in ((pdf_a, "GG"), (pdf_b, "AV")):
        al = spread(static_alphas(summary, p), 5)
        lines = line_data(ax)
        assert len(lines) == len(al)
        for (x, y), a in zip(lines, al):
            np.testing.assert_array_equal(x, m)
            np.testing.assert_array_equal(y, summary["mobilisation_pdf"].sel(prep=p, alpha=a).values)
        assert ax.get_title() == f"({'a' if p == 'GG' else 'b'}) {p}"
    slide = fig.axes[3]
    n_sliding = int(summary["slide_quasi_sliding"].values.astype(bool).sum())
    assert n_sliding > 0
    dashes = [c for c in slide.collections if isinstance(c, LineCollection)]
    assert len(dashes) == 1 and len(dashes[0].get_segments()) == n_sliding
    assert f"{n_sliding} contacts" in slide.get_title()


def test_files_are_pictures_of_the_figures(summary, tmp_path):
    """The PNG decodes at the size of the drawn figure (tight box plus the 0.1 in pad) and
    is not blank; the PDF has a page."""
    dpi = 60
    paths = make_figures(summary, tmp_path, dpi=dpi)
    assert len(paths) == 2 * len(FIGURES)
    for name in FIGURES:
        fig = FIGURES[name](summary)
        fig.set_dpi(dpi)
        box = fig.get_tightbbox(fig.canvas.get_renderer())
        want = ((box.height + 0.2) * dpi, (box.width + 0.2) * dpi)
        plt.close(fig)
        img = mpimg.imread(tmp_path / f"{name}.png")
        assert img.ndim == 3
        assert abs(img.shape[0] - want[0]) <= 1.5 and abs(img.shape[1] - want[1]) <= 1.5, \
            (name, img.shape, want)
        ink = (img[..., :3] < 0.9).any(axis=-1).mean()       # share of pixels not white
        assert 0.01 < ink < 0.9, (name, ink)
        pdf = (tmp_path / f"{name}.pdf").read_bytes()
        assert pdf.startswith(b"%PDF-") and b"/Type /Page" in pdf


def test_figures_survive_missing_data(summary, tmp_path):
    """A scale where nothing was fitted and nothing is static still gives every figure, each
    saying there is no data."""
    bare = summary[["layer_outcome", "n_static", "n_flowing"]].copy()
    bare["n_static"][:] = 0
    bare.attrs = {"scale": "empty"}
    for name, draw_fig in FIGURES.items():
        fig = draw_fig(bare)
        texts = [t.get_text() for ax in fig.axes for t in ax.texts]
        plt.close(fig)
        assert any(t.startswith("no ") for t in texts), (name, texts)
        assert all(not line_data(ax) or name == "fig5_micro" for ax in fig.axes), name
    paths = make_figures(bare, tmp_path, dpi=50)
    assert sorted(p.name for p in paths) == sorted(f"{n}.{e}" for n in FIGURES for e in ("png", "pdf"))
    csv_, md, tex = write_table1(bare, tmp_path)
    assert len(list(csv.DictReader(open(csv_)))) == 0
    assert "\\begin{tabular}" in tex.read_text()


def test_table1(summary, tmp_path):
    """Every fitted (prep, alpha) is a row; its numbers are the summary's (CSV to 6 digits,
    Markdown and LaTeX to the printed digits)."""
    csv_, md, tex = write_table1(summary, tmp_path)
    rows = list(csv.DictReader(open(csv_)))
    fitted = int(summary["fit_status"].sum())
    assert len(rows) == fitted
    assert [float(r["alpha"]) for r in rows] == sorted(float(r["alpha"]) for r in rows)
    for r in rows:
        sel = dict(prep=r["prep"], alpha=float(r["alpha"]))
        assert int(summary["fit_status"].sel(**sel)) == 1
        for name in ("G_over_E1", "E2_over_E1", "nu21", "tau", "G_over_E1_stderr", "Delta_min",
                     "n_loads"):
            assert float(r[name]) == pytest.approx(float(summary[name].sel(**sel)), rel=1e-5)
    n_gg = int(summary["fit_status"].sel(prep="GG").sum())
    md_text = md.read_text()
    assert md_text.count(" | GG | ") == n_gg
    g = float(summary["G_over_E1"].sel(prep="GG", alpha=0))
    ge = float(summary["G_over_E1_stderr"].sel(prep="GG", alpha=0))
    assert f"| 0° | GG | {g:.3f} ± {ge:.3f} |" in md_text
    text = tex.read_text()
    assert text.count(r"\\") == fitted + 1 and r"$\nu_{21}$" in text
    tau = float(summary["tau"].sel(prep="AV", alpha=20))
    assert f"AV & {float(summary['G_over_E1'].sel(prep='AV', alpha=20)):.3f} &" in text
    assert f"${tau:.0f}^\\circ$" in text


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
    assert mpimg.imread(tmp_path / "f" / "fig1_layer.png").ndim == 3


def test_figures_with_a_subset_of_preparations(draw):
    """Two preparations and two thetas: fig 2 draws both, fig 5 has two rows."""
    ds = synthetic_summary(preps=("RL", "AV"), alphas=(0.0, 10.0), thetas=(0.0, -60.0))
    fig = draw("fig2_profiles", ds)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert [s.split(",")[0] for s in labels] == ["RL", "AV"]
    fig5 = draw("fig5_micro", ds)
    assert sum(ax.name == "polar" for ax in fig5.axes) == 2
    for name in FIGURES:
        draw(name, ds)
