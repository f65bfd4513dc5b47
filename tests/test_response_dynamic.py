"""Dynamic relaxation response on the DEM, against the linear solve (issue 5).

This 300-grain RL layer (alpha = 0, seed 1, h = 7.2 <d>), 6 loads at the default depth
(top 1.5-3 <d> below the local surface; centres 2.4-3.9 <d> deep). Measured, as
max over t |a - b| / peak over t of |sigma_nn| (linear, or the dynamic one at F0):

* dynamic vs linear, per load: 0.4-1.6 % at theta = 0; 1.0-6.6 % at theta = -60 and
  1.4-9.2 % at theta = 60 (one load of 6 above 5 % at each angle: a few contacts slide or
  open in the relaxation, 0-3 per load); the mean profile over the 6 loads: 0.6, 2.1,
  2.5 %. So at +-60 deg the 5 % holds for the mean profile, not for every load: tested so.
* dynamic at F0/2 vs F0 (theta = 0), per load: 0.03-1.7 %; at -F0 vs F0: 0.1-6.2 % per load
  (a pull of 1 <m> g opens a contact under one load), 0.9 % for the mean profile.

With seed 2 the figures are alike (theta = 60: per load 0.3-5.8 %, mean 2.0 %).
"""
import numpy as np
import pytest

from incline.prepare import PrepareConfig, prepare_layer
from incline.response.api import respond

THETAS = [0.0, 60.0]


@pytest.fixture(scope="module")
def layer():
    return prepare_layer(PrepareConfig(prep="RL", alpha=0.0, n_grains=300, seed=1))


@pytest.fixture(scope="module")
def dynamic(layer):
    return respond(layer, thetas=THETAS, n_loads=6, method="dynamic", seed=0)


@pytest.fixture(scope="module")
def linear(layer):
    return respond(layer, thetas=THETAS, n_loads=6, method="linear", seed=0)


def _rel(a, b, ref):
    """max over t of |a - b| / peak over t of |ref_nn|; arrays (load, theta, component, t)
    or, for mean profiles, (theta, component, t)."""
    return np.abs(a - b).max(axis=(-2, -1)) / np.abs(ref[..., 0, :]).max(axis=-1)


def test_dynamic_response_is_linear_in_F0_for_normal_loads(layer, dynamic):
    half = respond(layer, thetas=[0.0], n_loads=6, method="dynamic", seed=0, F0=0.5)
    d = dynamic.sigma.values[:, :1]
    assert _rel(d, half.sigma.values, d).max() < 0.05
    np.testing.assert_allclose(half.sum_nn.values, 1.0, atol=0.01)


def test_dynamic_response_is_reversible_on_the_mean_profile(layer, dynamic):
    rev = respond(layer, thetas=[0.0], n_loads=6, method="dynamic", seed=0, F0=-1.0)
    d = dynamic.sigma.values[:, :1].mean(axis=0)
    assert _rel(d, rev.sigma.values.mean(axis=0), d).max() < 0.05
    np.testing.assert_allclose(rev.sum_nn.values, 1.0, atol=0.01)   # divided by F0 < 0


def test_dynamic_and_linear_agree_for_normal_loads(dynamic, linear):
    assert np.array_equal(linear.load_grain.values, dynamic.load_grain.values)
    d, l = dynamic.sigma.values[:, :1], linear.sigma.values[:, :1]
    assert _rel(d, l, l).max() < 0.05


def test_dynamic_and_linear_mean_profiles_agree_for_oblique_loads(dynamic, linear):
    d, l = dynamic.sigma.values[:, 1:].mean(axis=0), linear.sigma.values[:, 1:].mean(axis=0)
    assert _rel(d, l, l).max() < 0.05


def test_dynamic_sum_rules(dynamic):
    th = np.deg2rad(THETAS)
    np.testing.assert_allclose(dynamic.sum_nn.values, np.broadcast_to(np.cos(th), (6, 2)), atol=0.01)
    np.testing.assert_allclose(dynamic.sum_tn.values, np.broadcast_to(np.sin(th), (6, 2)), atol=0.01)
    assert (dynamic.static.values == 1).all() and (dynamic.n_slid.values >= 0).all()
