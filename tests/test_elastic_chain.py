"""Known answer through the whole chain: layer -> respond (linear) -> profiles -> fit.

Layers cut from a rhombic lattice of touching, unstressed discs (contacts at +-36 degrees
from the lattice's vertical, kt = kn / 2: stiff along that vertical, E2/E1 ~ 0.43), rotated
by a known angle gamma; 15 % of the contacts removed at random (seeded), which keeps the
lattice's mirror symmetry on average and so its stiff axis at tau = gamma, and makes the
loads' profiles scatter like those of a disordered packing. Two orientations that no
symmetry of the problem maps onto each other (15.4 and 54 degrees; the mirror t -> -t
gives -gamma, a swap of n and t 90 - gamma). The direct tensor of the same layers
(incline.homogenise) is the independent answer for the moduli.

The continuum description itself has a systematic error on this lattice (a couple of
degrees; docs/elastic.md gives the measured values): the test measures it on the ordered
lattice (no dilution, no scatter) of the same orientation and adds it in quadrature to
the bootstrap error of the disordered ensemble (3 layers x 12 loads).
"""
import numpy as np
import pytest

from incline.elastic.fit import fit_profiles
from incline.elastic.tensor import orthotropic_from_stiffness
from incline.homogenise.lattice import rhombic_layer
from incline.homogenise.tangent import layer_stiffness_nt
from incline.response.api import respond
from incline.response.profiles import reduce_profiles


def _chain(p, q, m, seeds=(0, 1, 2), dilution=0.15, n_boot=30):
    responses, direct = [], []
    for seed in seeds:
        ds = rhombic_layer(36.0, p, q, m=m, thickness=16.0, dilution=dilution, seed=seed)
        C, _ = layer_stiffness_nt(ds)
        direct.append(C)
        responses.append(respond(ds, n_loads=12, method="linear", seed=seed))
    gamma = float(ds.attrs["lattice_gamma"])
    fit = fit_profiles(reduce_profiles(responses), map_size=3, n_boot=n_boot)
    return gamma, fit, orthotropic_from_stiffness(np.mean(direct, axis=0))


@pytest.mark.parametrize("p,q,m", [(3, -1, 20), (1, -1, 60)])
def test_known_stiff_axis_comes_back(p, q, m):
    gamma, fit, direct = _chain(p, q, m)
    tau, se = float(fit["tau"]), float(fit["tau_stderr"])
    assert np.isfinite(se) and se > 0
    _, ordered, _ = _chain(p, q, m, seeds=(0,), dilution=0.0, n_boot=0)
    systematic = abs((float(ordered["tau"]) - gamma + 90.0) % 180.0 - 90.0)
    assert systematic < 3.0          # the continuum description of the ordered lattice
    diff = (tau - gamma + 90.0) % 180.0 - 90.0
    # within three total standard errors (bootstrap and the systematic) of the known axis...
    assert abs(diff) < 3 * np.hypot(se, systematic), (tau, se, systematic, gamma)
    # ... and far from what a swap of n and t (90 - gamma) or a sign of t (-gamma) would give
    for wrong in (90.0 - gamma, -gamma):
        assert abs((tau - wrong + 90.0) % 180.0 - 90.0) > 3 * np.hypot(se, systematic) + 10.0
    # the direct tensor of the same layers: same axis, and the fit's moduli near its own
    assert abs((direct["tau"] - gamma + 90.0) % 180.0 - 90.0) < 3.0
    assert float(fit["E2_over_E1"]) == pytest.approx(direct["E2_over_E1"], abs=0.1)
