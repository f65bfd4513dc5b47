"""The psi convention, P(psi), the Fourier fit and the characteristic angles."""
import numpy as np
import pytest

from incline.micro import angles


def test_psi_convention():
    # normal pointing down into the layer (-y = +n): psi = 0; along +x (= +t): 90; a normal
    # and its opposite give the same angle; (1, -1)/sqrt2 goes into the layer and downhill: 45
    nx = np.array([0.0, 0.0, 1.0, -1.0, 1.0, -1.0, 1.0])
    ny = np.array([-1.0, 1.0, 0.0, 0.0, -1.0, 1.0, 1.0])
    psi = angles.contact_angle(nx, ny)
    np.testing.assert_allclose(psi, [0.0, 0.0, 90.0, 90.0, 45.0, 45.0, 135.0], atol=1e-12)
    # gravity g (sin alpha, -cos alpha) points at psi = alpha
    a = np.radians(17.0)
    assert angles.contact_angle(np.sin(a), -np.cos(a)) == pytest.approx(17.0)


def test_psi_is_the_axis_of_the_normal_in_0_180():
    """Random normals, and ones a rounding away from the axis n (where psi mod 180 rounds to
    180): psi lies in [0, 180), the axis (sin psi, -cos psi) is parallel to the normal, and a
    normal and its opposite share psi."""
    rng = np.random.default_rng(5)
    phi = rng.uniform(-np.pi, np.pi, 2000)
    tiny = np.array([1e-17, -1e-17, 1e-300, -1e-300, 0.0, -0.0])
    nx = np.concatenate([np.cos(phi), tiny, tiny])
    ny = np.concatenate([np.sin(phi), -np.ones(tiny.size), np.ones(tiny.size)])
    psi = angles.contact_angle(nx, ny)
    assert psi.min() >= 0.0 and psi.max() < 180.0
    r = np.radians(psi)
    cross = np.sin(r) * ny + np.cos(r) * nx        # (sin psi, -cos psi) x (nx, ny)
    np.testing.assert_allclose(cross, 0.0, atol=1e-12)
    d = np.mod(angles.contact_angle(-nx, -ny) - psi + 90.0, 180.0) - 90.0
    np.testing.assert_allclose(d, 0.0, atol=1e-12)
    np.testing.assert_allclose(psi[-2 * tiny.size:], 0.0, atol=1e-12)


def test_histogram_bins_centred_on_axes():
    c, e = angles.psi_bins(36)
    assert c[0] == 0.0 and c[18] == 90.0
    assert e[0] == -2.5 and e[-1] == 177.5
    # 179 wraps into the first bin, 2.4 too, 2.6 into the second
    P = angles.angle_histogram([179.0, 2.4, 2.6, 90.0], 36)
    np.testing.assert_allclose(P * 5.0, [0.5, 0.25] + [0.0] * 16 + [0.25] + [0.0] * 17)


def _quantile_sample(a, b, order, n):
    """Deterministic angles whose distribution is the Fourier density (a, b): the inverse
    of its CDF at the midpoints of n equal-probability intervals."""
    grid = np.linspace(0.0, 180.0, 200001)
    pdf = angles.fourier_curve(grid, a, b, order)
    assert pdf.min() > 0
    cdf = np.concatenate([[0.0], np.cumsum(0.5 * (pdf[1:] + pdf[:-1]) * np.diff(grid))])
    cdf /= cdf[-1]
    return np.interp((np.arange(n) + 0.5) / n, cdf, grid)


@pytest.mark.parametrize("a,b", [([0.3, 0.2], [-0.1, 0.25]), ([-0.5, 0.0], [0.0, -0.4]),
                                 ([0.0, 0.0], [0.0, 0.0])])
def test_fourier_fit_recovers_known_coefficients(a, b):
    a, b = np.array(a), np.array(b)
    psi = _quantile_sample(a, b, 4, 40000)
    fa, fb = angles.fourier_coefficients(psi, 4)
    # the quantile sample approximates the density to O(1/n) and the CDF grid to 1e-9
    np.testing.assert_allclose(fa, a, atol=2e-4)
    np.testing.assert_allclose(fb, b, atol=2e-4)


def test_fourier_fit_of_a_lower_order_distribution_has_no_higher_terms():
    psi = _quantile_sample(np.array([0.4]), np.array([0.3]), 2, 40000)
    fa, fb = angles.fourier_coefficients(psi, 8)
    np.testing.assert_allclose(fa, [0.4, 0, 0, 0], atol=2e-4)
    np.testing.assert_allclose(fb, [0.3, 0, 0, 0], atol=2e-4)


def test_weights_equal_repeated_angles():
    psi = np.array([10.0, 70.0, 130.0])
    w = np.array([1.0, 2.0, 1.0])
    rep = np.array([10.0, 70.0, 70.0, 130.0])
    np.testing.assert_allclose(angles.fourier_coefficients(psi, 4, w),
                               angles.fourier_coefficients(rep, 4))
    np.testing.assert_allclose(angles.angle_histogram(psi, 18, w), angles.angle_histogram(rep, 18))


@pytest.mark.parametrize("a,b", [([0.3, 0.5], [0.1, -0.2]), ([0.0, 2.0], [0.0, 0.0]),
                                 ([0.2, -0.6], [0.35, 0.1]), ([0.1, 0.0], [0.0, 0.0])])
def test_characteristic_angles_match_brute_force(a, b):
    a, b = np.array(a), np.array(b)
    lobes, troughs = angles.characteristic_angles(a, b, 4)
    g = np.arange(720_000) * (180.0 / 720_000)
    P = angles.fourier_curve(g, a, b, 4)
    left, right = np.roll(P, 1), np.roll(P, -1)
    maxima = np.sort(g[(P > left) & (P >= right)])
    minima = np.sort(g[(P < left) & (P <= right)])
    assert maxima.size == np.isfinite(lobes).sum() and minima.size == np.isfinite(troughs).sum()
    np.testing.assert_allclose(lobes[np.isfinite(lobes)], maxima, atol=5e-4)
    np.testing.assert_allclose(troughs[np.isfinite(troughs)], minima, atol=5e-4)
    # lobes and troughs alternate around the circle
    if maxima.size == 2:
        labels = np.array([1, 1, 0, 0])[np.argsort(np.concatenate([lobes, troughs]))]
        assert np.all(np.diff(labels) != 0)


def test_single_harmonic_has_one_lobe():
    # P ~ 1 + 0.5 cos 2 psi: one lobe at 0 (along n), one trough at 90
    lobes, troughs = angles.characteristic_angles([0.5, 0.0], [0.0, 0.0], 4)
    np.testing.assert_allclose(lobes, [0.0, np.nan], atol=1e-9)
    np.testing.assert_allclose(troughs, [90.0, np.nan], atol=1e-9)


def test_isotropic_and_bad_order():
    assert np.all(np.isnan(angles.characteristic_angles([0, 0], [0, 0], 4)[0]))
    with pytest.raises(ValueError, match="even"):
        angles.harmonics(3)
