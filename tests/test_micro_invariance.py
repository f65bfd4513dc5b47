"""Every quantity of incline.micro is unchanged by a shift of the configuration along the
periodic direction and by relabelling contacts (i <-> j); one layer of 3600 grains is fast."""
import time

import numpy as np
import pytest

from incline.micro import analyse_layer
from test_micro_builders import jittered_layer

PARAMS = dict(band_bottom=1.5, band_top=1.5)


def _compare(m0, m1, skip=()):
    assert set(m0.data_vars) == set(m1.data_vars)
    for v in m0.data_vars:
        if v in skip:
            continue
        np.testing.assert_allclose(m1[v].values, m0[v].values, rtol=1e-10, atol=1e-12,
                                   err_msg=v)


@pytest.mark.parametrize("shift", [0.37, 7.5, 19.99])
def test_shift_along_the_period(shift):
    ds = jittered_layer(20, 12, seed=3)
    m0 = analyse_layer(ds, **PARAMS)
    L = ds.attrs["L"]
    # the same layer, moved along x (its surface, base and h are those of the layer)
    shifted = ds.assign(x=("grain", np.mod(ds.x.values + shift, L), ds.x.attrs))
    m1 = analyse_layer(shifted, **PARAMS)
    assert int(m0.n_s) > 0 and 0 < float(m0.frac_own_weight) < 1
    _compare(m0, m1, skip=("sliding_t",))
    # contact positions move with the layer
    d = np.mod(m1.sliding_t.values - m0.sliding_t.values - shift + L / 2, L) - L / 2
    np.testing.assert_allclose(d, 0.0, atol=1e-9)


def test_relabelling_contacts():
    # swapping i and j of a contact reverses its normal; fn and ft (along the rotated
    # tangent) stay: the force of j on i is the opposite of that of i on j
    ds = jittered_layer(20, 12, seed=4)
    m0 = analyse_layer(ds, **PARAMS)
    sw = np.arange(ds.sizes["contact"]) % 3 == 0
    ci, cj = ds.contact_i.values, ds.contact_j.values
    swapped = ds.assign(contact_i=("contact", np.where(sw, cj, ci)),
                        contact_j=("contact", np.where(sw, ci, cj)),
                        nx=("contact", np.where(sw, -ds.nx.values, ds.nx.values)),
                        ny=("contact", np.where(sw, -ds.ny.values, ds.ny.values)))
    m1 = analyse_layer(swapped, **PARAMS)
    # the contact point divides the branch in the ratio of the radii from either end
    _compare(m0, m1)


def test_a_layer_of_3600_grains_is_fast():
    ds = jittered_layer(60, 59, seed=1)         # 3600 grains, about 7000 contacts
    assert ds.sizes["grain"] == 3600
    analyse_layer(ds)
    t0 = time.perf_counter()
    m = analyse_layer(ds)
    elapsed = time.perf_counter() - t0
    assert np.isfinite(float(m.Z))
    # about 10 ms here; the bound only catches an accidental O(N^2) or Python loop
    assert elapsed < 0.5
