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
* at F0 = 0.01 <m> g no contact slides, opens or closes and dynamic and linear agree per
  load to 0.01 % at every angle: the linear solve is the DEM's small-load limit, and the
  per-load gaps at F0 = 1 are the DEM's own nonlinearity (contacts near the load that
  reach the Coulomb cone: 8-11 per angle over the 6 loads).

The dynamic profiles coarse-grain the change of every contact force on the baseline
geometry (``dynamic_geometry="baseline"``), as the linear ones do; with each state's own
geometry the static forces times the change of the branch vectors add 0.7-1.0 % at
F0 = 0.01 (measured), a term the paper's "difference of the contact forces" leaves out.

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


@pytest.fixture(scope="module")
def small_force(layer):
    """F0 = 0.01 <m> g, far inside the linear regime: no contact slides, opens or closes."""
    kw = dict(thetas=[0.0, -60.0, 60.0], n_loads=6, seed=0, F0=0.01)
    return respond(layer, method="dynamic", **kw), respond(layer, method="linear", **kw)


def test_dynamic_and_linear_agree_per_load_in_the_linear_regime(small_force):
    """The linear solve is the DEM's own small-load limit, load by load and at every angle
    (measured: at most 0.01 % of the sigma_nn peak)."""
    d, l = small_force
    assert (d.n_slid.values == 0).all() and (d.n_opened.values == 0).all()
    assert (d.n_closed.values == 0).all()
    assert _rel(d.sigma.values, l.sigma.values, l.sigma.values).max() < 0.001


def test_ramped_load_reaches_the_same_equilibrium_in_the_linear_regime(layer, small_force):
    ramped = respond(layer, thetas=[60.0], n_loads=6, seed=0, F0=0.01, method="dynamic",
                     ramp_time=5.0)
    d = small_force[0].sigma.values[:, 2:]
    assert ramped.attrs["ramp_time"] == 5.0
    assert _rel(ramped.sigma.values, d, d).max() < 0.001
    assert ramped.steps.values.min() > small_force[0].steps.values[:, 2].min()


def test_bad_ramp_is_refused(layer):
    with pytest.raises(ValueError, match="ramp_time"):
        respond(layer, thetas=[0.0], n_loads=1, seed=0, method="dynamic", ramp_time=-1.0)


def test_force_difference_pairs_contacts_across_states():
    """A contact stored the other way round (j, i) is the same contact with the opposite
    force; one present in one state only counts as zero force in the other; the geometry
    is the baseline's."""
    from incline.response.coarse import tn_components
    from incline.response.dynamic import force_difference
    base = {"x": np.array([0.0, 0.0, 1.0]), "y": np.array([0.0, 1.0, 1.0]),
            "contact_i": np.array([0, 1]), "contact_j": np.array([1, 2]),
            "nx": np.array([0.0, 1.0]), "ny": np.array([1.0, 0.0]),
            "fn": np.array([1.0, 2.0]), "ft": np.array([0.0, 0.0])}
    after = {"x": np.array([0.1, 0.1, 1.2]), "y": np.array([0.0, 1.0, 1.0]),
             "contact_i": np.array([1, 0]), "contact_j": np.array([0, 2]),
             "nx": np.array([0.0, 0.7071067811865476]), "ny": np.array([-1.0, 0.7071067811865476]),
             "fn": np.array([1.5, 0.5]), "ft": np.array([0.25, 0.0])}
    c, (dt, dn) = force_difference(base, after, ys=2.0, L=10.0)
    # pairs sorted: (0, 1), (0, 2), (1, 2); force of the lower index on the higher
    # (0, 1): after, 1 on 0 is 1.5 (0, -1) + 0.25 (1, 0), so 0 on 1 is (-0.25, 1.5)
    ex = np.array([-0.25 - 0.0, 0.5 * 0.7071067811865476, 0.0 - 2.0])
    ey = np.array([1.5 - 1.0, 0.5 * 0.7071067811865476, 0.0])
    et, en = tn_components(ex, ey)
    np.testing.assert_allclose(dt, et, atol=1e-15)
    np.testing.assert_allclose(dn, en, atol=1e-15)
    # geometry from the baseline positions: branch of (0, 2) is (1, 1)
    np.testing.assert_allclose(c.lt, [0.0, 1.0, 1.0])
    np.testing.assert_allclose(c.ln, [-1.0, -1.0, 0.0])


def test_dynamic_sum_rules(dynamic):
    th = np.deg2rad(THETAS)
    np.testing.assert_allclose(dynamic.sum_nn.values, np.broadcast_to(np.cos(th), (6, 2)), atol=0.01)
    np.testing.assert_allclose(dynamic.sum_tn.values, np.broadcast_to(np.sin(th), (6, 2)), atol=0.01)
    assert (dynamic.static.values == 1).all()


def _pocket(kn=1000.0, mu=0.5):
    """A grain (2) resting on two fixed ones (0, 1), branch vectors at 60 deg from the
    horizontal, with the DEM's own overlaps for its weight: fn = 1 / (2 sin 60) on each
    contact, ft = 0."""
    from incline.layer import make_layer_dataset
    fn0 = 1.0 / np.sqrt(3.0)
    d = 1.0 - fn0 / kn                      # centre distance: overlap fn0 / kn
    c, s = 0.5, np.sqrt(3) / 2
    x = np.array([5.0 - d * c, 5.0 + d * c, 5.0]); y = np.array([0.0, 0.0, d * s])
    ci, cj = np.array([0, 1]), np.array([2, 2])
    lx = x[cj] - x[ci]; ly = y[cj] - y[ci]
    return make_layer_dataset(x, y, np.full(3, 0.5), np.ones(3), np.array([1, 1, 0]), ci, cj,
                              lx / d, ly / d, np.array([fn0, fn0]), np.zeros(2), alpha=0,
                              mu=mu, kn=kn, kt=0.5 * kn, L=20.0, dt=1e-3, seed=0,
                              prep="hand", outcome="static")


def test_pocket_relaxation_against_the_coulomb_cone():
    """A grain in a pocket pushed at theta = 60: below the load at which its first contact
    reaches the Coulomb cone, the DEM relaxation is the linear (= incremental) response and
    no contact slides, opens or closes; above it the linear response breaks the Coulomb
    condition on that contact, the incremental path slides it, and the relaxed DEM state is
    Coulomb-admissible, away from the linear answer."""
    from incline.response.dynamic import respond_dynamic, response_criterion
    from incline.response.incremental import path_loads
    from incline.response.linear import LinearResponse
    ds = _pocket()
    mu = ds.attrs["mu"]
    lr = LinearResponse(ds, eps=0.0)
    for F0, slides in ((0.2, False), (0.8, True)):
        lin, _, _ = lr.point_loads([2], [60.0], F0)
        path, _, info = path_loads(lr, [2], [60.0], F0)
        fn_l, ft_l = lr.fn + lin["dfn_spring"][0, 0], lr.ft + lin["dft_spring"][0, 0]
        st = respond_dynamic(ds, [2], [60.0], F0, ramp_time=20.0)[0][0]
        order = np.argsort(st["contact_i"])
        assert list(zip(st["contact_i"][order], st["contact_j"][order])) == [(0, 2), (1, 2)]
        fn_d, ft_d = st["fn"][order], st["ft"][order]
        assert st["diagnostics"]["static"] == 1 and st["diagnostics"]["n_opened"] == 0
        assert info["status"][0, 0] == 0 and info["n_slid"][0, 0] == int(slides)
        assert (np.abs(ft_d) <= mu * fn_d).all()
        tol = 2 * response_criterion(ds, None, F0).force_tol    # the relaxation's criterion
        if not slides:
            assert st["diagnostics"]["n_slid"] == 0 and st["diagnostics"]["n_closed"] == 0
            assert (np.abs(ft_l) < mu * fn_l).all()
            np.testing.assert_allclose(fn_d, fn_l, rtol=0, atol=tol)
            np.testing.assert_allclose(ft_d, ft_l, rtol=0, atol=tol)
        else:
            assert np.abs(ft_l[0]) > mu * fn_l[0]       # the linear answer is not admissible
            assert np.abs(ft_d - ft_l).max() > 10 * tol


def test_incremental_path_is_the_quasi_static_dem_response(layer):
    """The incremental Coulomb path (incline.response.incremental) is the DEM relaxation
    under a slowly ramped load, load by load, at F0 = 1 where contacts slide. Measured on
    this layer (6 loads, theta 0 / 60): per load at most 0.07 / 0.25 % of the sigma_nn peak
    from the DEM ramped over 50 time units (1-3 contacts slide per load), where the linear
    solve is 1.0 / 7.1 % off; from the DEM with the load applied at once, 1.1 / 3.2 %, the
    size of the DEM's own at-once vs ramped gap (1.0 / 2.9 %: dynamic overshoot)."""
    kw = dict(thetas=THETAS, n_loads=6, seed=0)
    inc = respond(layer, method="incremental", **kw)
    ramped = respond(layer, method="dynamic", ramp_time=50.0, **kw)
    lin = respond(layer, method="linear", **kw)
    assert (inc.path_status.values == 0).all() and (inc.path_lam.values == 1.0).all()
    assert inc.n_slid.values.sum() >= 6                     # the path is not the linear one
    r = ramped.sigma.values
    assert _rel(inc.sigma.values, r, r).max() < 0.01
    assert _rel(lin.sigma.values, r, r).max() > 0.05


def test_incremental_path_follows_the_dem_near_alpha_c():
    """The case the linear solve cannot follow: a GG layer near its alpha_c (N = 300,
    alpha_c ~ 27 deg; at 25 deg), where contacts near the cone slide and stick again under
    F0 = 1. Measured (6 loads, theta 0 / 60, % of the sigma_nn peak, per load, nn): the
    incremental path within 0.29 / 0.78 % of the DEM ramped in 20 steps over 50 time
    units, the linear solve up to 6.4 / 29 % off it; the DEM at once differs from the
    ramped one by up to 4.5 / 8.6 %. With all components the 20-step ramp leaves up to
    4.9 % (sigma_tt of one load), 1.4 % with 100 steps over 200 time units: the path is the
    quasi-static limit, which the finer ramp approaches; so the finer one here."""
    lay = prepare_layer(PrepareConfig(prep="GG", alpha=25.0, n_grains=300, seed=1))
    assert lay.attrs["outcome"] == "static"
    kw = dict(thetas=THETAS, n_loads=6, seed=0)
    inc = respond(lay, method="incremental", **kw)
    ramped = respond(lay, method="dynamic", ramp_time=200.0, ramp_steps=100, **kw)
    lin = respond(lay, method="linear", **kw)
    assert (inc.path_status.values == 0).all()
    r = ramped.sigma.values
    got = _rel(inc.sigma.values, r, r)
    assert got.max() < 0.02
    assert _rel(lin.sigma.values, r, r)[:, 1].max() > 10 * got[:, 1].max()
