"""The paper's figures 1-6, figure 7 (vibration modes) and table 1, from the summary dataset alone (``incline.collect``);
never runs a simulation. Matplotlib with the Agg backend; PNG and PDF.

Each ``figN_*`` function takes the summary dataset and returns the matplotlib Figure it drew
(:data:`FIGURES` maps the names to them); :func:`make_figures` draws them all (or ``only``
some) and writes each as ``<name>.png`` and ``<name>.pdf`` under a folder.
"""
from __future__ import annotations

from ._common import save
from .elastic import fig2_profiles, fig3_fitting, fig4_moduli
from .layers import fig1_layer
from .micro import fig5_micro, fig6_mobilisation
from .modes import fig7_modes
from .table import write_table1

FIGURES = {
    "fig1_layer": fig1_layer,
    "fig2_profiles": fig2_profiles,
    "fig3_fitting": fig3_fitting,
    "fig4_moduli": fig4_moduli,
    "fig5_micro": fig5_micro,
    "fig6_mobilisation": fig6_mobilisation,
    "fig7_modes": fig7_modes,
}

__all__ = ["FIGURES", "make_figures", "write_table1"] + list(FIGURES)


def make_figures(summary, outdir, dpi=150, only=None):
    """Write the figures (PNG and PDF) of ``summary`` under ``outdir``; returns the paths."""
    names = list(FIGURES) if not only else list(only)
    unknown = [n for n in names if n not in FIGURES]
    if unknown:
        raise ValueError(f"unknown figure(s) {unknown}; choose among {list(FIGURES)}")
    paths = []
    for n in names:
        paths += save(FIGURES[n](summary), outdir, n, dpi)
    return paths
