"""Direct elastic tensor from the tangent stiffness (incline.homogenise) against the closed
form of a rhombic lattice of touching discs, unrotated and rotated by known angles."""
import numpy as np
import pytest

from incline.elastic.tensor import orthotropic_from_stiffness
from incline.homogenise.lattice import lattice_angle, rhombic_layer, rhombic_stiffness
from incline.homogenise.tangent import stiffness_voigt_sim, to_nt


def test_unrotated_lattice_exact():
    ds = rhombic_layer(36.0, 1, 0, m=8, thickness=14.0)
    C, info = stiffness_voigt_sim(ds)
    Ca = rhombic_stiffness(36.0, 0.0)
    assert info["residual"] < 1e-12
    assert np.abs(C - Ca).max() < 1e-9 * np.abs(Ca).max()
    r = orthotropic_from_stiffness(to_nt(C))
    # beta < 45 with kt < kn: the stiff axis is the vertical, i.e. along n (tau = 0)
    assert min(r["tau"], 180 - r["tau"]) < 1e-6 and r["T"] < 0.6


@pytest.mark.parametrize("p,q", [(3, -1), (2, -1), (1, -1), (3, 1)])
def test_rotated_lattice(p, q):
    gamma = lattice_angle(36.0, p, q)
    ds = rhombic_layer(36.0, p, q, m=8, thickness=14.0)
    assert ds.attrs["lattice_gamma"] == pytest.approx(gamma)
    C, _ = stiffness_voigt_sim(ds)
    Ca = rhombic_stiffness(36.0, gamma)
    # the affine boundary and the free surface perturb the discs' rotations (the rolling
    # "gear" mode of this bipartite contact network does not decay): docs/elastic.md
    assert np.abs(C - Ca).max() < 5e-3 * np.abs(Ca).max()
    r = orthotropic_from_stiffness(to_nt(C))
    ra = orthotropic_from_stiffness(to_nt(Ca))
    # a CCW rotation gamma of the lattice puts its stiff axis at tau = gamma (not -gamma,
    # not 90 - gamma): the frame conversion t = x, n = -y
    assert ra["tau"] == pytest.approx(gamma % 180, abs=1e-6)
    assert r["tau"] == pytest.approx(gamma % 180, abs=0.1)
    assert r["T"] == pytest.approx(ra["T"], rel=5e-3)
    assert r["G_over_E1"] == pytest.approx(ra["G_over_E1"], rel=5e-3)
    assert r["nu21"] == pytest.approx(ra["nu21"], rel=1e-2)


def test_window_checks():
    ds = rhombic_layer(36.0, 1, 0, m=8, thickness=14.0)
    with pytest.raises(ValueError, match="window"):
        stiffness_voigt_sim(ds, window=(0.8, 0.2))
    with pytest.raises(ValueError, match="at least 1"):
        stiffness_voigt_sim(ds, window=(0.4, 0.6), margin=2.0)
    flow = ds.copy(); flow.attrs["outcome"] = "flowing"
    with pytest.raises(ValueError, match="not static"):
        stiffness_voigt_sim(flow)


def test_band_and_window_do_not_matter_for_a_homogeneous_lattice():
    # a homogeneous material: the tensor of a thin band inside a wide relaxed window is the
    # tensor of the default window (both equal the closed form)
    ds = rhombic_layer(36.0, 1, 0, m=8, thickness=20.0)
    Ca = rhombic_stiffness(36.0, 0.0)
    for window, band in (((0.05, 0.95), (0.4, 0.6)), ((0.3, 0.7), (0.4, 0.6)),
                         ((0.05, 0.95), (0.1, 0.3))):
        C, _ = stiffness_voigt_sim(ds, window=window, band=band)
        assert np.abs(C - Ca).max() < 1e-9 * np.abs(Ca).max(), (window, band)
    with pytest.raises(ValueError, match="inside the window"):
        stiffness_voigt_sim(ds, window=(0.3, 0.7), band=(0.2, 0.6))


def test_a_layer_too_thin_for_a_bulk_band_gives_nan_and_says_so():
    from incline.homogenise.direct import layer_dataset
    thin = rhombic_layer(36.0, 1, 0, m=8, thickness=4.0)
    out = layer_dataset(thin, window=(0.15, 0.85), margin=2.0)
    assert out.attrs["direct_status"] == "too_thin"
    assert np.isnan(out["C"].values).all() and np.isnan(float(out["tau"]))
    ok = layer_dataset(rhombic_layer(36.0, 1, 0, m=8, thickness=14.0))
    assert ok.attrs["direct_status"] == "ok" and np.isfinite(ok["C"].values).all()
