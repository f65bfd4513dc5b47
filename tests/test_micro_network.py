"""Quasi-sliding contacts, mobilisation bounds, Z* on hand-built networks, and the checks
of the contact list."""
import numpy as np
import pytest

from incline.micro import analyse_layer, defaults
from incline.micro.network import network_from_layer, own_weight_grains
from test_micro_builders import SQ3, assert_static, layer, stacked_lattice

ALPHA, MU, M, R = 10.0, 0.5, 6, 8


def sliding_square():
    """Tilted square lattice whose bottom-row horizontal contacts are exactly at the
    Coulomb limit: their mobilisation is (2R - 1) sin(alpha) / (2 mu p) = 1."""
    p = (2 * R - 1) * np.sin(np.radians(ALPHA)) / (2 * MU)
    ds, kinds = stacked_lattice("square", M, R, alpha=ALPHA, mu=MU, p=p)
    assert_static(ds)
    return ds, kinds


def test_known_sliding_contacts_in_a_tilted_square_lattice():
    ds, kinds = sliding_square()
    m = analyse_layer(ds, band_bottom=0.0, band_top=1.0)
    y = ds.y.values
    ci = ds.contact_i.values
    row1_h = (kinds == "horizontal") & np.isclose(y[ci], 1.0)
    # the next row of horizontal contacts is at (2R - 3)/(2R - 1) = 13/15, vertical contacts
    # at tan(alpha) / mu = 0.35: only the bottom row slides
    assert int(m.n_s) == M
    np.testing.assert_array_equal(np.sort(m.sliding_contact.values), np.flatnonzero(row1_h))
    np.testing.assert_allclose(m.sliding_mobilisation.values, 1.0)
    # contact points midway between two grains of row 1 (y = 1): t = 1, 2, .., M (mod L)
    np.testing.assert_allclose(np.sort(m.sliding_t.values), np.sort(np.mod(np.arange(1, M + 1), M)))
    np.testing.assert_allclose(m.sliding_n.values, ds.attrs["y_surface"] - 1.0)
    np.testing.assert_allclose(m.sliding_psi.values, 90.0)          # along the slope
    # S = (2 n_c - n_s) / (3 N): n_c = 2 M R (one support and one horizontal per grain)
    assert float(m.S) == pytest.approx((4 * M * R - M) / (3 * M * R))
    # mean bulk mobilisation: vertical contacts tan(alpha)/mu; horizontals in row k
    # (2 (R - k) + 1) / (2R - 1); bulk = rows 1..7 (weights: 2 for contacts between two
    # bulk grains, 1 for the substrate contact and the contact with row 8)
    v = np.tan(np.radians(ALPHA)) / MU
    h = np.array([(2 * (R - k) + 1) / (2 * R - 1) for k in range(1, R)])
    w_v = np.array([1] + [2] * (R - 2) + [1])           # supports of rows 1..8
    expected = (v * w_v.sum() + 2 * h.sum()) / (w_v.sum() + 2 * h.size)
    assert float(m.mobilisation_mean) == pytest.approx(expected)
    # with epsilon = 0.15 the second row (13/15 = 0.867 >= 0.85) joins
    m2 = analyse_layer(ds, band_bottom=0.0, band_top=1.0, epsilon=0.15)
    assert int(m2.n_s) == 2 * M


def _with_mobilisation(values):
    """The alpha = 0 square lattice with the tangential forces of the first len(values)
    horizontal contacts set to give these mobilisations (no longer in equilibrium: the
    classification by mobilisation does not need it)."""
    ds, kinds = stacked_lattice("square", M, R, p=1.0)
    ft = ds.ft.values.copy()
    idx = np.flatnonzero(kinds == "horizontal")[: len(values)]
    ft[idx] = np.asarray(values) * MU * ds.fn.values[idx] * np.where(np.arange(len(values)) % 2, -1, 1)
    return ds.assign(ft=("contact", ft, ds.ft.attrs)), idx


def test_epsilon_threshold_is_inclusive():
    ds, idx = _with_mobilisation([1.0, 0.995, 0.99, 0.9899, 0.5])
    m = analyse_layer(ds, epsilon=0.01)
    np.testing.assert_array_equal(np.sort(m.sliding_contact.values), idx[:3])


def test_mobilisation_bounds():
    tol = defaults.MOBILISATION_TOL
    # just above 1 but within the static tolerance: kept, counted sliding, in the last bin
    ds, idx = _with_mobilisation([1.0 + 0.5 * tol])
    m = analyse_layer(ds, band_bottom=0.0, band_top=0.0, mobilisation_bins=10)
    assert int(m.n_s) == 1
    pdf = m.mobilisation_pdf.values
    assert pdf.sum() * 0.1 == pytest.approx(1.0)
    assert pdf[-1] > 0 and np.all(pdf[1:-1] == 0)
    # beyond the tolerance: refused, naming the contact
    ds, idx = _with_mobilisation([1.0 + 2 * tol])
    with pytest.raises(ValueError, match=f"contact {idx[0]}"):
        analyse_layer(ds)


def test_mobilisation_of_a_static_random_network_lies_in_bounds():
    # a static lattice at the Coulomb limit: every mobilisation in [0, 1 + tol]
    ds, _ = sliding_square()
    m = analyse_layer(ds, band_bottom=0.0, band_top=0.0)
    assert float(m.mobilisation_mean) <= 1.0
    assert m.mobilisation_pdf.sum() * (1.0 / m.mobilisation_pdf.size) == pytest.approx(1.0)


def triangle_stack(with_top=False, side_force=0.2, extra_rattler=False):
    """Fixed grains F0..F2 at y = 0, x = 0, 1, 2; A and B resting on them at y = sqrt3/2,
    pushed apart by a horizontal contact A-B (fn = side_force); C resting on A and B at
    y = sqrt3. With ``with_top``, E rests on C alone (straight above it). With
    ``extra_rattler``, a grain G with no contact. Forces in equilibrium (frictionless),
    solved from the force balance of each grain. Returns (dataset, names)."""
    names = ["F0", "F1", "F2", "A", "B", "C"]
    x = [0.0, 1.0, 2.0, 0.5, 1.5, 1.0]
    y = [0.0, 0.0, 0.0, SQ3 / 2, SQ3 / 2, SQ3]
    if with_top:
        names.append("E"); x.append(1.0); y.append(SQ3 + 1.0)
    if extra_rattler:
        names.append("G"); x.append(4.0); y.append(1.5)
    g = {n: i for i, n in enumerate(names)}
    pairs = [("F0", "A"), ("F1", "A"), ("F1", "B"), ("F2", "B"), ("A", "B"), ("A", "C"),
             ("B", "C")] + ([("C", "E")] if with_top else [])
    x, y = np.array(x), np.array(y)
    ci = np.array([g[a] for a, _ in pairs]); cj = np.array([g[b] for _, b in pairs])
    nx, ny = (x[cj] - x[ci]), (y[cj] - y[ci])
    # loads: E (1) on C; C (1 + E) on A and B symmetric; then A, B on their two supports
    wE = 1.0 if with_top else 0.0
    fn = {}
    if with_top:
        fn[("C", "E")] = wE
    fCA = (1.0 + wE) / SQ3                              # two supports at 30 deg from vertical
    fn[("A", "C")] = fn[("B", "C")] = fCA
    fn[("A", "B")] = side_force
    # A: supports F0 (normal (0.5, sqrt3/2)) and F1 (normal (-0.5, sqrt3/2)) balance
    # weight (0, -1), C's push -fCA (0.5, sqrt3/2) and B's push -side_force (1, 0)
    rhs = -(np.array([0.0, -1.0]) - fCA * np.array([0.5, SQ3 / 2]) - side_force * np.array([1.0, 0.0]))
    fF0A, fF1A = np.linalg.solve(np.array([[0.5, -0.5], [SQ3 / 2, SQ3 / 2]]), rhs)
    fn[("F0", "A")], fn[("F1", "A")] = fF0A, fF1A
    # B mirrors A
    fn[("F2", "B")], fn[("F1", "B")] = fF0A, fF1A
    f = np.array([fn[pr] for pr in pairs])
    assert np.all(f > 0)
    ds = layer(x, y, np.full(x.size, 0.5), [1, 1, 1] + [0] * (x.size - 3), ci, cj, f,
               np.zeros(f.size), L=8.0, nx=nx, ny=ny)
    return ds, names


def test_triangle_stack_is_static():
    for kw in ({}, {"with_top": True}):
        ds, _ = triangle_stack(**kw)
        assert_static(ds)


def test_own_weight_grain_on_top_of_a_triangle():
    ds, names = triangle_stack()
    ow = own_weight_grains(network_from_layer(ds))
    assert [n for n, o in zip(names, ow) if o] == ["C"]
    m = analyse_layer(ds, band_bottom=0.0, band_top=0.0)
    assert int(m.n_bulk) == 3 and int(m.n_own_weight) == 1
    assert float(m.frac_own_weight) == pytest.approx(1 / 3)
    assert float(m.Z) == pytest.approx((4 + 4 + 2) / 3)        # A: F0 F1 B C; B: F1 F2 A C
    assert float(m.Z_star) == pytest.approx(3.0)               # C and its two contacts gone


def test_own_weight_is_not_iterated():
    # E rests on C: E carries only its own weight; C now holds E up and stays, so does
    # everything below it
    ds, names = triangle_stack(with_top=True)
    ow = own_weight_grains(network_from_layer(ds))
    assert [n for n, o in zip(names, ow) if o] == ["E"]
    m = analyse_layer(ds, band_bottom=0.0, band_top=0.0)
    assert float(m.Z_star) == pytest.approx((4 + 4 + 2) / 3)


def test_rattler_counts_as_own_weight():
    ds, names = triangle_stack(extra_rattler=True)
    m = analyse_layer(ds, band_bottom=0.0, band_top=0.0)
    assert int(m.n_own_weight) == 2                            # C and the contactless G
    assert float(m.Z) == pytest.approx((4 + 4 + 2 + 0) / 4)
    assert float(m.Z_star) == pytest.approx(3.0)


def test_own_weight_on_a_slope_with_friction():
    # a grain resting on two fixed grains on a slope, held by normal and frictional forces
    # in equilibrium; its contacts all push it against gravity: own weight.
    # A second grain leaning on it from uphill along the slope makes it load-bearing.
    a = np.radians(15.0)
    x = np.array([0.0, 1.0, 0.5]); y = np.array([0.0, 0.0, SQ3 / 2])
    ci, cj = np.array([0, 1]), np.array([2, 2])
    n = np.stack([x[cj] - x[ci], y[cj] - y[ci]], axis=1)
    t = np.stack([-n[:, 1], n[:, 0]], axis=1)
    # friction with zero net torque: ft0 = -ft1 = 0.05; normal forces from the force balance
    ft = np.array([0.05, -0.05])
    target = np.array([-np.sin(a), np.cos(a)]) - ft @ t
    fn = np.linalg.solve(n.T, target)
    assert np.all(fn > 0)
    ds = layer(x, y, [0.5] * 3, [1, 1, 0], ci, cj, fn, ft, L=6.0, alpha=15.0, mu=0.5)
    assert_static(ds)
    assert own_weight_grains(network_from_layer(ds)).tolist() == [False, False, True]
    # add an uphill neighbour pushing along the slope (+t) with 0.3: it has a component
    # 0.3 sin(alpha) = 0.078 along gravity, above the default tolerance
    x2 = np.r_[x, -0.5]; y2 = np.r_[y, SQ3 / 2]
    ds2 = layer(x2, y2, [0.5] * 4, [1, 1, 0, 0], np.r_[ci, 3], np.r_[cj, 2], np.r_[fn, 0.3],
                np.r_[ft, 0.0], L=6.0, alpha=15.0, mu=0.5)
    assert not own_weight_grains(network_from_layer(ds2))[2]
    assert own_weight_grains(network_from_layer(ds2), tol=0.1)[2]


def test_zero_force_and_substrate_pairs_are_ignored():
    ds, names = triangle_stack()
    # add a listed pair F0-F1 (two fixed grains) and make A-B carry no force
    ds2 = layer(ds.x.values, ds.y.values, ds.radius.values, ds.fixed.values,
                np.r_[ds.contact_i.values, 0], np.r_[ds.contact_j.values, 1],
                np.where(np.arange(ds.sizes["contact"] + 1) == 4, 0.0, np.r_[ds.fn.values, 5.0]),
                np.r_[ds.ft.values, 0.0], L=8.0)
    m = analyse_layer(ds2, band_bottom=0.0, band_top=0.0)
    assert int(m.n_c) == 6                                   # 7 listed minus A-B, minus F0-F1
    assert float(m.Z) == pytest.approx((3 + 3 + 2) / 3)


def test_inconsistent_contacts_are_refused():
    ds, _ = triangle_stack()
    flipped = ds.assign(nx=-ds.nx, ny=-ds.ny)
    with pytest.raises(ValueError, match="branch vector"):
        analyse_layer(flipped)
    with pytest.raises(ValueError, match="unit"):
        analyse_layer(ds.assign(nx=2 * ds.nx))
    bad = ds.copy()
    bad["contact_j"] = ds.contact_j.copy(data=np.r_[ds.contact_j.values[:-1], 99])
    with pytest.raises(ValueError, match="out of range"):
        analyse_layer(bad)


def test_flowing_layer_is_refused():
    ds, _ = triangle_stack()
    ds.attrs["outcome"] = "flowing"
    with pytest.raises(ValueError, match="flowing"):
        analyse_layer(ds)


def test_bad_parameters_are_refused():
    ds, _ = triangle_stack()
    with pytest.raises(ValueError, match="epsilon"):
        analyse_layer(ds, epsilon=1.5)
    with pytest.raises(ValueError, match="even"):
        analyse_layer(ds, order=5)
    with pytest.raises(ValueError, match="unknown"):
        analyse_layer(ds, bands=3)
    frictionless = ds.copy()
    frictionless.attrs["mu"] = 0.0
    with pytest.raises(ValueError, match="mu > 0"):
        analyse_layer(frictionless)
