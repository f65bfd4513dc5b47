"""The Fourier slab model against a real-space finite-element solution (incline.elastic.fem).

Q9 elements, 1/8 and 1/16 of h, strip |t| <= 10 h with clamped ends. The FE error is
O(size^2) (measured ratio 3.4-4.2 per halving); at size 1/16 it is 0.05-0.25 % of the
sigma_nn peak for a point load at the bottom and a Gaussian load (w_F = 0.3 h) at depth
0.5 (a point load at depth 0.5 converges alike but from 1.5 %: the singularity is nearer).
"""
import numpy as np
import pytest

from incline.elastic import response_profiles, table1_parameters
from incline.elastic.fem import fem_profiles

CASES = {
    "GG20": table1_parameters(20.0, "GG"),
    "distinct": dict(tau=30.0, R=1.5, T=0.5, nu21=0.1),
}


@pytest.mark.parametrize("name", list(CASES))
@pytest.mark.parametrize("depth, w_F", [(1.0, 0.0), (0.5, 0.3)])
def test_fem_converges_to_the_model(name, depth, w_F):
    p = CASES[name]
    errs = []
    for size in (1 / 8, 1 / 16):
        f = fem_profiles(**p, theta=-60.0, depth=depth, size=size, w_F=w_F)
        sel = np.abs(f["t"]) <= 3.0
        ref = response_profiles(f["t"][sel], theta=-60.0, depth=depth, w_F=w_F, **p)
        peak = np.abs(ref["nn"]).max()
        errs.append(max(np.abs(f[c][sel] - ref[c]).max() for c in ("nn", "tn", "tt")) / peak)
    assert errs[1] < errs[0] / 3           # second-order convergence towards the model
    assert errs[1] < 5e-3                  # the 0.5 % of the peak
