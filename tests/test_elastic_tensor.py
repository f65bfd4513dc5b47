"""Orthotropic numbers of a stiffness tensor (incline.elastic.tensor): round trips with the
model's own rotated stiffness, the labelling E2 <= E1 and the frame sense of tau."""
import numpy as np
import pytest

from incline.elastic.stroh import stiffness_nt
from incline.elastic.tensor import orthotropic_from_stiffness, rotated_compliance


@pytest.mark.parametrize("tau,R,T,nu21", [(93.0, 0.79, 0.80, 0.20), (24.0, 1.3, 0.5, 0.3),
                                          (150.0, 0.4, 0.3, -0.1), (66.0, 1.12, 0.49, 0.17),
                                          (1.0, 0.68, 0.94, 0.25)])
def test_round_trip(tau, R, T, nu21):
    r = orthotropic_from_stiffness(stiffness_nt(tau, R, T, nu21))
    assert r["tau"] == pytest.approx(tau, abs=1e-6)
    for k, v in (("R", R), ("T", T), ("nu21", nu21)):
        assert r[k] == pytest.approx(v, rel=1e-8, abs=1e-10)
    assert r["coupling"] < 1e-8


def test_soft_axis_first_is_relabelled():
    # (1/T, R/T, tau + 90) is the same material as (T, R, tau): E2 > E1 input gives T <= 1
    tau, R, T, nu21 = 30.0, 0.9, 0.6, 0.2
    C = stiffness_nt(tau, R, T, nu21)
    Cswap = stiffness_nt(tau + 90.0, R / T, 1.0 / T, nu21 / T)
    assert np.allclose(C / C.max(), Cswap / Cswap.max(), atol=1e-12)
    r = orthotropic_from_stiffness(Cswap)
    assert r["T"] == pytest.approx(T) and r["tau"] == pytest.approx(tau, abs=1e-6)


def test_stiff_axis_along_n_and_along_t():
    # a tensor stiff along n (C_nn,nn large) has tau = 0; stiff along t has tau = 90
    C = np.diag([3.0, 1.0, 0.8]); C[0, 1] = C[1, 0] = 0.3
    assert orthotropic_from_stiffness(C)["tau"] == pytest.approx(0.0, abs=1e-6)
    C2 = C[[1, 0, 2]][:, [1, 0, 2]]
    assert orthotropic_from_stiffness(C2)["tau"] == pytest.approx(90.0, abs=1e-6)


def test_rotation_sense():
    # axis 1 at +tau from +n towards +t: the compliance rotated by tau is diagonal-block
    C = stiffness_nt(35.0, 0.7, 0.5, 0.2)
    Sp = rotated_compliance(np.linalg.inv(C), 35.0)
    assert abs(Sp[0, 2]) < 1e-12 and abs(Sp[1, 2]) < 1e-12
    assert Sp[0, 0] < Sp[1, 1]            # axis 1 the stiff one
    Sm = rotated_compliance(np.linalg.inv(C), -35.0)
    assert abs(Sm[0, 2]) > 1e-3


def test_not_a_material():
    with pytest.raises(ValueError, match="positive definite"):
        orthotropic_from_stiffness(np.diag([1.0, -1.0, 1.0]))
    with pytest.raises(ValueError, match="finite 3x3"):
        orthotropic_from_stiffness(np.ones((2, 2)))
