"""The roughness of the base (issue 19, item 4): ``--base-spacing`` and ``--base-d-scale``
give the fixed discs the requested spacing and diameters exactly, their defaults give
today's substrate bit for bit, the mean gap between neighbouring base discs is the spacing
minus the mean diameter, and a base a grain could fall through is refused."""
from __future__ import annotations

import numpy as np
import pytest

from incline.dem import grains as G
from incline.errors import InputError
from incline.prepare.api import prepare_to_file
from incline.prepare.box import substrate_and_sizes
from incline.prepare.settings import PrepareConfig
from incline.io import read_netcdf


def test_defaults_give_todays_substrate_bit_for_bit():
    """Default options: n_sub = round(L), diameters drawn as before (the code before the
    options, written out here)."""
    L = 37.41
    x, y, r, m = G.substrate(np.random.default_rng(5), L)
    rng = np.random.default_rng(5)
    n_sub = max(3, int(round(L)))
    d = G.draw_diameters(rng, n_sub)
    np.testing.assert_array_equal(x, (np.arange(n_sub) + 0.5) * (L / n_sub))
    np.testing.assert_array_equal(r, 0.5 * d)
    np.testing.assert_array_equal(y, 0.5 * d)
    np.testing.assert_array_equal(m, G.masses(d))


@pytest.mark.parametrize("spacing, scale", [(1.5, 1.0), (0.75, 0.5), (2.0, 2.0), (1.0, 0.3)])
def test_spacing_and_diameters_are_the_requested_ones(spacing, scale):
    """Spacing L / round(L / spacing) (equal to the request when it divides L), every
    neighbour pair that apart (periodic), diameters scale x the grains' draw, each disc
    resting on y = 0."""
    L = 60.0
    x, y, r, _ = G.substrate(np.random.default_rng(1), L, spacing=spacing, d_scale=scale)
    n = int(round(L / spacing))
    assert len(x) == n
    gaps = np.diff(np.r_[x, x[0] + L])
    np.testing.assert_allclose(gaps, spacing, rtol=0, atol=1e-12)
    d = G.draw_diameters(np.random.default_rng(1), n) * scale
    np.testing.assert_array_equal(2 * r, d)
    np.testing.assert_array_equal(y, r)
    assert (2 * r).min() >= scale * 0.8 - 1e-12 and (2 * r).max() <= scale * 1.2 + 1e-12


def test_mean_gap_between_base_discs():
    """Surface gap between neighbours s - R_i - R_{i+1}: its mean is s - d_scale <d> (the
    uniform distribution's mean diameter is 1), within 4 standard errors."""
    L, s, k = 4000.0, 1.3, 0.8
    x, _, r, _ = G.substrate(np.random.default_rng(2), L, spacing=s, d_scale=k)
    gap = s - r - np.roll(r, -1)
    se = gap.std(ddof=1) / np.sqrt(len(gap))  # neighbours share a disc: se is a lower bound
    assert abs(gap.mean() - (s - k)) < 4 * np.sqrt(2) * se


def test_layer_has_the_requested_base():
    """A real layer (RL, N = 60) on a sparse base of small discs: its fixed grains have the
    spacing and sizes asked for, and the box sizes and the layer's grains are as without
    the options (the base is drawn first, from the same generator)."""
    cfg = PrepareConfig(prep="RL", alpha=0.0, n_grains=60, seed=0, aspect=0.5,
                        max_time=100.0, base_spacing=1.2, base_d_scale=0.5)
    L, (xs, ys, rs, _), d = substrate_and_sizes(cfg, np.random.default_rng(0))
    n = int(round(L / 1.2))
    np.testing.assert_allclose(np.diff(xs), L / n, atol=1e-12)
    assert rs.max() <= 0.5 * 0.5 * 1.2 + 1e-12
    L0, _, d0 = substrate_and_sizes(PrepareConfig(prep="RL", n_grains=60, aspect=0.5),
                                    np.random.default_rng(0))
    assert L0 == L and len(d0) == len(d)


def test_layer_file_records_the_base(tmp_path):
    cfg = PrepareConfig(prep="RL", alpha=0.0, n_grains=60, seed=0, aspect=0.5,
                        max_time=100.0, base_spacing=1.3, base_d_scale=0.8)
    ds = read_netcdf(prepare_to_file(cfg, tmp_path / "l.nc"))
    fixed = ds.fixed.values == 1
    x = np.sort(ds.x.values[fixed])
    L = ds.attrs["L"]
    np.testing.assert_allclose(np.diff(x), L / round(L / 1.3), atol=1e-9)
    assert ds.attrs["prep_base_spacing"] == 1.3 and ds.attrs["prep_base_d_scale"] == 0.8
    assert ds.attrs["outcome"] == "static"
    assert (ds.y.values[~fixed] > 0).all()  # no grain fell through the base


@pytest.mark.parametrize("spacing, scale", [(1.7, 1.0), (1.0, 0.2), (3.0, 1.5)])
def test_base_a_grain_falls_through_is_refused(spacing, scale):
    """Widest gap spacing - d_scale d_min >= d_min: one error naming base_spacing."""
    cfg = PrepareConfig(prep="RL", n_grains=400, aspect=0.25, base_spacing=spacing,
                        base_d_scale=scale)
    with pytest.raises(InputError, match="base_spacing"):
        cfg.validate()


def test_the_defaults_are_accepted():
    PrepareConfig(prep="RL", n_grains=400, aspect=0.25).validate()
    PrepareConfig(prep="RL", n_grains=400, aspect=0.25, base_spacing=1.55).validate()
