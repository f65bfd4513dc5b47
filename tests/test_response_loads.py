"""Load points: reproducible from the seed, one per bin along the slope, in the top layer."""
import numpy as np
import pytest

from incline.response.loads import choose_load_grains, contact_counts, load_path_grains
from incline.response.synthetic import jittered_packing


@pytest.fixture(scope="module")
def packing():
    return jittered_packing(48, 10, seed=11)


def test_reproducible_spread_and_on_top(packing):
    a = choose_load_grains(packing, 12, seed=5)
    assert np.array_equal(a, choose_load_grains(packing, 12, seed=5))
    assert not np.array_equal(a, choose_load_grains(packing, 12, seed=6))
    assert a.size == 12 and np.unique(a).size == 12
    L = packing.attrs["L"]
    x = np.sort(packing.x.values[a])
    gaps = np.diff(np.r_[x, x[0] + L])
    assert gaps.max() < 2 * L / 12 + 2.0           # one per bin of width L/12
    top = (packing.y + packing.radius).values
    ys = packing.attrs["y_surface"]
    assert (top[a] > ys - 1.5).all()               # the top layer of grains
    cnt = contact_counts(packing.sizes["grain"], packing.contact_i.values, packing.contact_j.values)
    assert (cnt[a] >= 2).all() and (packing.fixed.values[a] == 0).all()


def test_load_path_excludes_floating_clusters():
    fixed = np.array([1, 0, 0, 0, 0])
    m = load_path_grains(fixed, [0, 1, 3], [1, 2, 4])
    assert m.tolist() == [False, True, True, False, False]


def test_bad_count(packing):
    with pytest.raises(ValueError):
        choose_load_grains(packing, 0)
