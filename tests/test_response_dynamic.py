"""Dynamic relaxation response on the DEM, against the linear solve (issue 5).

Measured on this 300-grain RL layer (h = 8 <d>), 6 loads: at theta = 0 the per-load
bottom profiles of the two methods differ by 0.3-4.2 % of the sigma_nn peak and the
dynamic response at F0/2 and F0 by 0.3-2.9 %. At theta = -60 deg, loads where contacts
open or close in the dynamic run (3 of 6) are not linear at F0 = 1 <m> g (F0/2 and F0
differ by up to 70 %), so neither comparison holds there: see the closing note of issue 5.
"""
import numpy as np
import pytest

from incline.prepare import PrepareConfig, prepare_layer
from incline.response.api import respond


@pytest.fixture(scope="module")
def layer():
    return prepare_layer(PrepareConfig(prep="RL", alpha=0.0, n_grains=300, seed=1))


@pytest.fixture(scope="module")
def dynamic(layer):
    return respond(layer, thetas=[0.0], n_loads=6, method="dynamic", seed=0)


def test_dynamic_response_is_linear_in_F0_for_normal_loads(layer, dynamic):
    half = respond(layer, thetas=[0.0], n_loads=6, method="dynamic", seed=0, F0=0.5)
    d, h = dynamic.sigma.values, half.sigma.values
    peak = np.abs(d[:, :, 0, :]).max(axis=-1)
    assert (np.abs(d - h).max(axis=(2, 3)) / peak).max() < 0.05


def test_dynamic_and_linear_bottom_profiles_agree_for_normal_loads(layer, dynamic):
    lin = respond(layer, thetas=[0.0], n_loads=6, method="linear", seed=0)
    d, l = dynamic.sigma.values, lin.sigma.values
    peak = np.abs(d[:, :, 0, :]).max(axis=-1)
    assert (np.abs(d - l).max(axis=(2, 3)) / peak).max() < 0.05
    # the substrate carries the overload in the dynamic response too
    np.testing.assert_allclose(dynamic.sum_nn.values, 1.0, atol=0.01)
