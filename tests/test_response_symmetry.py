"""Symmetry of the mean bottom profile on an ensemble (issue 5): at alpha = 0 nothing tells
+t from -t, so for theta = 0 the ensemble mean of sigma_nn (and sigma_tt) is even in t and
that of sigma_tn odd, to within the standard error of the mean. Linear method, small RL
layers (N = 300, h ~ 7.5 <d>), default load grains.

Measured with these 4 layers x 12 loads: the largest |mean(t) -+ mean(-t)| / 2 over the
121-point grid is 2.1 (nn), 1.7 (tn), 3.3 (tt) times its standard error (0.6-1.0 % of the
sigma_nn peak); the largest asymmetry of a single load is on average 5.2-5.4 times the
largest sem, so the test can see an asymmetry.
"""
import numpy as np
import pytest

from incline.prepare import PrepareConfig, prepare_layer
from incline.response.api import respond

SEEDS = (0, 1, 2, 3)


@pytest.fixture(scope="module")
def per_load():
    s = []
    for seed in SEEDS:
        lay = prepare_layer(PrepareConfig(prep="RL", alpha=0.0, n_grains=300, seed=seed))
        assert lay.attrs["outcome"] == "static"
        s.append(respond(lay, [0.0], 12).sigma.values[:, 0])   # (load, component, t)
    return np.concatenate(s)


def _parts(s, sign):
    """Per-load (s(t) - sign s(-t)) / 2: the part that a symmetric (sign +1: even) mean lacks."""
    return 0.5 * (s - sign * s[..., ::-1])


@pytest.mark.parametrize("comp,k,sign", [("nn", 0, 1), ("tn", 1, -1), ("tt", 2, 1)])
def test_mean_profile_symmetry_at_alpha_0(per_load, comp, k, sign):
    a = _parts(per_load[:, k], sign)                  # (load, t); t grid symmetric about 0
    mean = a.mean(axis=0)
    sem = a.std(axis=0, ddof=1) / np.sqrt(a.shape[0])
    z = np.abs(mean) / np.maximum(sem, 1e-12)
    assert z.max() < 4.0, (comp, z.max())
    # and the test has power: single loads are far from symmetric
    assert np.abs(a).max(axis=1).mean() > 3 * sem.max()


def test_mean_sigma_nn_peaks_under_the_load(per_load):
    m = per_load[:, 0].mean(axis=0)
    t = np.linspace(-3, 3, m.size)
    assert abs(t[np.argmax(m)]) <= 0.25
