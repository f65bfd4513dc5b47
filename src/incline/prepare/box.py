"""What every protocol starts from: the period, the fixed rough substrate and the sizes of
the grains to place, drawn in that order from the protocol's random generator.

Substrate: a row of fixed, size-distributed discs resting on y = 0
(``incline.dem.grains.substrate``), their spacing ``cfg.base_spacing`` <d> (rounded to
divide the period) and their diameters ``cfg.base_d_scale`` times the grains'. Lengths in <d>, masses in <m>.
"""
from __future__ import annotations

from ..dem import grains as G
from .settings import PrepareConfig


def substrate_and_sizes(cfg: PrepareConfig, rng):
    """(L, (x, y, radius, mass) of the substrate, diameters of the n_grains grains)."""
    L = cfg.period()
    xs, ys, rs, ms = G.substrate(rng, L, cfg.size_dist, cfg.d_min, cfg.d_max,
                                 spacing=cfg.base_spacing, d_scale=cfg.base_d_scale)
    d = G.draw_diameters(rng, cfg.n_grains, cfg.size_dist, cfg.d_min, cfg.d_max)
    return L, (xs, ys, rs, ms), d


def grain_masses(cfg: PrepareConfig, d):
    """Masses of grains of diameters d (discs of one density, <m> = 1)."""
    return G.masses(d, cfg.size_dist, cfg.d_min, cfg.d_max)
