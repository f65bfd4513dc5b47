"""Per-mode and per-layer quantities on spectra known by hand."""
import numpy as np

from incline.modes import quantities as q


def test_participation_and_rotational_fraction_by_hand():
    n = 50
    e = np.zeros((3 * n, 3))
    e[0::3, 0] = 1.0 / np.sqrt(n)                    # uniform translation along x
    e[5, 1] = 1.0                                    # the rotation of grain 1 alone
    e[[0, 2], 2] = [np.sqrt(0.75), np.sqrt(0.25)]    # grain 0: 3/4 translation, 1/4 rotation
    np.testing.assert_allclose(q.participation_ratio(e), [1.0, 1.0 / n, 1.0 / n])
    np.testing.assert_allclose(q.rotational_fraction(e), [0.0, 1.0, 0.25])


def test_dos_and_omega_star_of_a_debye_law_with_a_plateau():
    """D = A omega below omega_c, A omega_c above (up to 2 omega_c): D/omega falls below 0.8 of
    its Debye level at omega_c / 0.8."""
    wc, top = 0.6, 1.2
    # frequencies with that density: inverse of the cumulative share
    u = (np.arange(200000) + 0.5) / 200000
    A = 1.0 / (wc ** 2 / 2 + wc * (top - wc))
    Fc = A * wc ** 2 / 2
    om = np.where(u < Fc, np.sqrt(2 * u / A), wc + (u - Fc) / (A * wc))
    edges = q.dos_edges(0.01, 2.0)
    dos = q.density_of_states(om, om.size, edges)
    assert np.isclose((dos * np.diff(edges)).sum(), 1.0, rtol=1e-12)
    centres = 0.5 * (edges[1:] + edges[:-1])
    np.testing.assert_allclose(dos[centres < 0.5], A * centres[centres < 0.5], rtol=0,
                               atol=0.01 * A * wc)
    assert abs(q.omega_star(dos, edges, 5, 0.8) - wc / 0.8) <= 0.011
    # a partial spectrum that stops before the fall has no omega*
    part = q.density_of_states(om[om < 0.7], om.size, edges, omega_top=0.7)
    assert np.isnan(part[-1]) and np.isnan(q.omega_star(part, edges, 5, 0.8))
