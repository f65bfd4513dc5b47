"""incline.micro on perfect lattices in static equilibrium: known Z, Z*, phi, S, angle
distribution, Fourier coefficients and characteristic angles."""
import numpy as np
import pytest

from incline.micro import analyse_layer
from test_micro_builders import SQ3, stacked_lattice

M, R = 6, 8


def analyse(kind, **kw):
    ds, kinds = stacked_lattice(kind, M, R, p=1.0)
    return ds, analyse_layer(ds, **kw)


def test_square_lattice_coordination_packing_redundancy():
    # rows k = 1..8 at y = k on a substrate row at y = 0: y_base = 0.5, y_surface = 8.5, h = 8.
    # bands 0 and 1: bulk = grain centres in [0.5, 7.5] = rows 1..7; slab = 7 whole rows.
    ds, m = analyse("square", band_bottom=0.0, band_top=1.0)
    assert ds.attrs["h"] == pytest.approx(8.0)
    assert int(m.n_bulk) == 7 * M and int(m.n_grains) == R * M
    assert float(m.Z) == pytest.approx(4.0)
    assert float(m.phi) == pytest.approx(np.pi / 4, rel=1e-12)
    # every mobile grain: one contact below (the first row: with the substrate) and one to
    # the right -> n_c = 2 N, S = 4 N / 3 N
    assert int(m.n_c) == 2 * R * M
    assert float(m.S) == pytest.approx(4.0 / 3.0)
    # S_bulk: per column 7 + 7 contacts shared by bulk grains only, the top row's support
    # shared half with row 8: (2 * 14.5) / (3 * 7)
    assert float(m.S_bulk) == pytest.approx(29.0 / 21.0)
    # frictionless at alpha = 0
    assert float(m.mobilisation_mean) == 0.0 and int(m.n_s) == 0


def test_square_lattice_own_weight_row_and_z_star():
    # only the top row carries only its own weight (horizontal contacts push sideways,
    # perpendicular to gravity). With no bands it is in the bulk.
    ds, m = analyse("square", band_bottom=0.0, band_top=0.0)
    assert int(m.n_own_weight) == M
    assert float(m.frac_own_weight) == pytest.approx(1.0 / R)
    # Z over all rows: 7 rows of 4, the top row 3; Z*: rows 1..6 keep 4, row 7 loses its
    # contact with row 8
    assert float(m.Z) == pytest.approx((7 * 4 + 3) / 8)
    assert float(m.Z_star) == pytest.approx((6 * 4 + 3) / 7)
    # excluding the top row from the bulk: nothing removed from the bulk, but row 7 still
    # loses its contact with the removed row 8
    _, m1 = analyse("square", band_bottom=0.0, band_top=1.0)
    assert float(m1.frac_own_weight) == 0.0
    assert float(m1.Z_star) == pytest.approx((6 * 4 + 3) / 7)


def test_square_lattice_profiles():
    # 8 profile bins of width h/8 = 1 <d>: bin m holds row R - m exactly
    ds, m = analyse("square", profile_bins=R)
    np.testing.assert_allclose(m.phi_profile.values, np.pi / 4, rtol=1e-12)
    np.testing.assert_array_equal(m.grains_profile.values, np.full(R, M))
    np.testing.assert_allclose(m.Z_profile.values, [3.0] + [4.0] * (R - 1))
    np.testing.assert_allclose(m.n.values, (np.arange(R) + 0.5) / R)


def test_square_lattice_angles_and_fourier():
    # psi = 0 (vertical) and 90 (along the slope), each half of the bulk contacts:
    # a_2 = 2<cos 2psi> = 0, a_4 = 2<cos 4psi> = 2, b = 0; lobes at 0 and 90, troughs 45, 135
    _, m = analyse("square", band_bottom=0.0, band_top=1.0)
    P = m.P_psi.values
    w = 180.0 / P.size
    assert P.sum() * w == pytest.approx(1.0)
    assert P[0] * w == pytest.approx(0.5) and P[P.size // 2] * w == pytest.approx(0.5)
    np.testing.assert_allclose(m.fourier_a.sel(harmonic=[2, 4]).values, [0.0, 2.0], atol=1e-12)
    np.testing.assert_allclose(m.fourier_b.values, 0.0, atol=1e-12)
    np.testing.assert_allclose(m.psi_lobe.values, [0.0, 90.0], atol=1e-6)
    np.testing.assert_allclose(m.psi_trough.values, [45.0, 135.0], atol=1e-6)
    fit = m.P_psi_fit
    step = float(fit.psi_fit[1] - fit.psi_fit[0])
    assert fit.values.sum() * step == pytest.approx(1.0)
    np.testing.assert_allclose(fit.sel(psi_fit=45.0).values, (1 - 2) / 180.0)


def test_hex_lattice():
    # rows at y = k dy (dy = sqrt(3)/2), y_base = 0.5, y_surface = 8 dy + 0.5. A bulk slab of
    # exactly 6 row spacings, [0.6, 0.6 + 6 dy], holds rows 1..6 (no centre on an edge); the
    # solid density is periodic in y there (rows 1..7 all present), so phi is exact.
    dy = SQ3 / 2
    ys = R * dy + 0.5
    band_top = ys - (0.6 + 6 * dy)
    ds, m = analyse("hex", band_bottom=0.1, band_top=band_top)
    assert float(m.phi) == pytest.approx(np.pi / (2 * SQ3), rel=1e-12)
    assert int(m.n_bulk) == 6 * M
    assert float(m.Z) == pytest.approx(6.0)
    # three contacts per mobile grain (two supports, one to the right): S = 6 N / 3 N
    assert float(m.S) == pytest.approx(2.0)
    # psi = 30, 90, 150 with equal weights: isotropic up to order 4 (first harmonic k = 6)
    P = m.P_psi.values * (180.0 / m.P_psi.size)
    np.testing.assert_allclose(P[[6, 18, 30]], 1.0 / 3.0)
    assert P.sum() == pytest.approx(1.0)
    np.testing.assert_allclose(m.fourier_a.values, 0.0, atol=1e-12)
    np.testing.assert_allclose(m.fourier_b.values, 0.0, atol=1e-12)
    assert np.all(np.isnan(m.psi_lobe.values)) and np.all(np.isnan(m.psi_trough.values))
    # order 6 sees the six-fold symmetry: a_6 = 2 <cos 6 psi> = -2 (cos 180, 540, 900)
    m6 = analyse_layer(ds, band_bottom=0.1, band_top=band_top, order=6)
    np.testing.assert_allclose(m6.fourier_a.sel(harmonic=6).values, -2.0)


def test_hex_lattice_z_star():
    # bulk rows 1..7 (band_top 0.6 <d> leaves out the top row 8, which carries only its own
    # weight); removing row 8 takes two contacts from each grain of row 7
    _, m = analyse("hex", band_bottom=0.0, band_top=0.6)
    assert int(m.n_bulk) == 7 * M
    assert float(m.Z) == pytest.approx(6.0)
    assert float(m.frac_own_weight) == 0.0
    assert float(m.Z_star) == pytest.approx((6 * 6 + 4) / 7)
    _, m0 = analyse("hex", band_bottom=0.0, band_top=0.0)
    assert int(m0.n_own_weight) == M and float(m0.frac_own_weight) == pytest.approx(1 / R)


def test_diamond_lattice_lobes_at_45_degrees():
    # the square lattice turned by 45 degrees: psi = 45 and 135, a_4 = -2
    _, m = analyse("diamond", band_bottom=0.0, band_top=1.0)
    assert float(m.Z) == pytest.approx(4.0)
    np.testing.assert_allclose(m.fourier_a.values, [0.0, -2.0], atol=1e-12)
    np.testing.assert_allclose(m.fourier_b.values, 0.0, atol=1e-12)
    np.testing.assert_allclose(m.psi_lobe.values, [45.0, 135.0], atol=1e-6)
    np.testing.assert_allclose(m.psi_trough.values, [0.0, 90.0], atol=1e-6)
    assert float(m.S) == pytest.approx(4.0 / 3.0)
