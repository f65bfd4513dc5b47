"""Every quantity of incline.micro is unchanged by a shift of the configuration along the
periodic direction and by relabelling contacts (i <-> j), on small layers and on one of the
paper's size (3600 grains). Its speed: benchmarks/micro_speed.py."""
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


def _shifted(ds, shift):
    """The same layer moved along x by ``shift`` (its surface, base and h are the layer's)."""
    return ds.assign(x=("grain", np.mod(ds.x.values + shift, ds.attrs["L"]), ds.x.attrs))


def _relabelled(ds, every):
    """Every ``every``-th contact with i and j swapped: its normal reverses; fn and ft (along
    the rotated tangent) stay, the force of j on i being the opposite of that of i on j."""
    sw = np.arange(ds.sizes["contact"]) % every == 0
    ci, cj = ds.contact_i.values, ds.contact_j.values
    return ds.assign(contact_i=("contact", np.where(sw, cj, ci)),
                     contact_j=("contact", np.where(sw, ci, cj)),
                     nx=("contact", np.where(sw, -ds.nx.values, ds.nx.values)),
                     ny=("contact", np.where(sw, -ds.ny.values, ds.ny.values)))


def _compare_shifted(m0, m1, shift, L):
    """Equal but for the contact positions, which move with the layer."""
    _compare(m0, m1, skip=("sliding_t",))
    d = np.mod(m1.sliding_t.values - m0.sliding_t.values - shift + L / 2, L) - L / 2
    np.testing.assert_allclose(d, 0.0, atol=1e-9)


@pytest.mark.parametrize("shift", [0.37, 7.5, 19.99])
def test_shift_along_the_period(shift):
    ds = jittered_layer(20, 12, seed=3)
    m0 = analyse_layer(ds, **PARAMS)
    m1 = analyse_layer(_shifted(ds, shift), **PARAMS)
    assert int(m0.n_s) > 0 and 0 < float(m0.frac_own_weight) < 1
    _compare_shifted(m0, m1, shift, ds.attrs["L"])


def test_relabelling_contacts():
    ds = jittered_layer(20, 12, seed=4)
    m0 = analyse_layer(ds, **PARAMS)
    m1 = analyse_layer(_relabelled(ds, 3), **PARAMS)
    # the contact point divides the branch in the ratio of the radii from either end
    _compare(m0, m1)


def test_shift_and_relabelling_of_a_layer_of_3600_grains():
    ds = jittered_layer(60, 59, seed=1)         # 3600 grains, about 7000 contacts
    assert ds.sizes["grain"] == 3600
    m0 = analyse_layer(ds)
    assert int(m0.n_s) > 0 and np.isfinite(float(m0.Z))
    shift = ds.attrs["L"] / 3 + 0.21
    m1 = analyse_layer(_relabelled(_shifted(ds, shift), 2))
    _compare_shifted(m0, m1, shift, ds.attrs["L"])
