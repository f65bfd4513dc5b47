"""Load points: reproducible from the seed, one per bin along the slope, at the chosen depth
below the local surface (default band) or in the top layer (``surface_tol``)."""
import numpy as np
import pytest

from incline.response.loads import (LOAD_DEPTH_MAX, LOAD_DEPTH_MIN, choose_load_grains,
                                    contact_counts, load_depths, load_path_grains,
                                    local_surface)
from incline.response.synthetic import jittered_packing


@pytest.fixture(scope="module")
def packing():
    return jittered_packing(48, 10, seed=11)


def _spread(packing, a, n):
    L = packing.attrs["L"]
    x = np.sort(packing.x.values[a])
    gaps = np.diff(np.r_[x, x[0] + L])
    assert gaps.max() < 2 * L / n + 2.0           # one per bin of width L/n


def test_reproducible_spread_and_on_top(packing):
    a = choose_load_grains(packing, 12, seed=5, surface_tol=0.5)
    assert np.array_equal(a, choose_load_grains(packing, 12, seed=5, surface_tol=0.5))
    assert not np.array_equal(a, choose_load_grains(packing, 12, seed=6, surface_tol=0.5))
    assert a.size == 12 and np.unique(a).size == 12
    _spread(packing, a, 12)
    top = (packing.y + packing.radius).values
    ys = packing.attrs["y_surface"]
    assert (top[a] > ys - 1.5).all()               # the top layer of grains
    cnt = contact_counts(packing.sizes["grain"], packing.contact_i.values, packing.contact_j.values)
    assert (cnt[a] >= 2).all() and (packing.fixed.values[a] == 0).all()


@pytest.mark.parametrize("band", [(LOAD_DEPTH_MIN, LOAD_DEPTH_MAX), (0.0, 1.0), (3.0, 4.5)])
def test_depth_band_reproducible_spread_and_at_depth(packing, band):
    kw = dict(depth_min=band[0], depth_max=band[1])
    a = choose_load_grains(packing, 12, seed=5, **kw)
    assert np.array_equal(a, choose_load_grains(packing, 12, seed=5, **kw))
    assert not np.array_equal(a, choose_load_grains(packing, 12, seed=6, **kw))
    assert a.size == 12 and np.unique(a).size == 12
    _spread(packing, a, 12)
    dep = load_depths(packing)[a]
    assert (dep >= band[0]).all() and (dep <= band[1]).all()
    cnt = contact_counts(packing.sizes["grain"], packing.contact_i.values, packing.contact_j.values)
    assert (cnt[a] >= 2).all() and (packing.fixed.values[a] == 0).all()


def test_default_is_the_depth_band(packing):
    assert np.array_equal(choose_load_grains(packing, 8, seed=3),
                          choose_load_grains(packing, 8, seed=3, depth_min=LOAD_DEPTH_MIN,
                                             depth_max=LOAD_DEPTH_MAX))
    assert LOAD_DEPTH_MIN > 0.5                    # below the top layer of grains


def test_local_surface_by_brute_force(packing):
    x, y, r = packing.x.values, packing.y.values, packing.radius.values
    fixed = packing.fixed.values.astype(bool); L = packing.attrs["L"]
    s = local_surface(x, y, r, fixed, L, window=1.0)
    dx = np.abs(x[:, None] - x[None, :]); dx = np.minimum(dx, L - dx)
    top = np.where(fixed, -np.inf, y + r)
    lo = np.where(dx <= 1.0 - 1 / 8, top[None, :], -np.inf).max(axis=1)   # cells of 1/8 <d>
    hi = np.where(dx <= 1.0 + 1 / 4, top[None, :], -np.inf).max(axis=1)
    assert (s >= lo).all() and (s <= hi).all()


def test_bad_band(packing):
    with pytest.raises(ValueError):
        choose_load_grains(packing, 4, depth_min=2.0, depth_max=1.0)


def test_load_path_excludes_floating_clusters():
    fixed = np.array([1, 0, 0, 0, 0])
    m = load_path_grains(fixed, [0, 1, 3], [1, 2, 4])
    assert m.tolist() == [False, True, True, False, False]


def test_bad_count(packing):
    with pytest.raises(ValueError):
        choose_load_grains(packing, 0)
