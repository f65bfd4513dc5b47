"""The orthotropic slab model (incline.elastic.model) against an independent formulation,
exact limits and symmetries (issue 3)."""
import math

import numpy as np
import pytest

from incline.elastic import (TABLE1, moduli, moduli_inverse, response_profiles,
                             table1_parameters)
from incline.elastic.model import (characteristic_roots, compliance_coefficients,
                                   make_slab)
from incline.elastic.stroh import profiles_reference, stiffness_nt

T121 = np.linspace(-3.0, 3.0, 121)
COMPS = ("nn", "tn", "tt")

# (tau, R, T, nu21): complex roots (R^2 < T), imaginary distinct roots (R^2 > T),
# degenerate (R^2 = T: isotropy and an anisotropic double root), strong anisotropy.
MATERIALS = {
    "isotropic": (0.0, 1.0, 1.0, 0.3),
    "complex": (66.0, 0.60, 0.49, 0.17),
    "distinct": (30.0, 1.5, 0.5, 0.1),
    "double_root": (125.0, math.sqrt(0.5), 0.5, -0.2),
    "strong": (10.0, 3.0, 0.2, 0.3),
    "GG0": tuple(table1_parameters(0.0, "GG").values()),
    "GG20": tuple(table1_parameters(20.0, "GG").values()),
}


def prof(t=T121, **kw):
    return response_profiles(t, **kw)


def params(name, theta, depth=1.0):
    tau, R, T, nu21 = MATERIALS[name]
    return dict(tau=tau, R=R, T=T, nu21=nu21, theta=theta, depth=depth)


def test_roots_solve_the_compatibility_quartic_and_compliance_is_the_rotation():
    # the quartic B Y^4 - 4F Y^3 + 2(H - C) Y^2 - 4D Y + A = 0 of model.py, and the
    # paper's A..H against a numerical rotation of tensors (stroh.stiffness_nt)
    for tau, R, T, nu21 in MATERIALS.values():
        A, B, C, D, F, H = compliance_coefficients(tau, R, T, nu21)
        for y in characteristic_roots(tau, R, T):
            assert y.imag > 0
            assert abs(B * y**4 - 4 * F * y**3 + 2 * (H - C) * y**2 - 4 * D * y + A) < 1e-12
        S = np.linalg.inv(stiffness_nt(tau, R, T, nu21))
        W = np.array([[A, -C, 2 * D], [-C, B, 2 * F], [2 * D, 2 * F, 2 * H]])
        np.testing.assert_allclose(S, W, atol=1e-12)


@pytest.mark.parametrize("name", list(MATERIALS))
@pytest.mark.parametrize("depth", [1.0, 0.5])
def test_agrees_with_independent_stroh_solution(name, depth):
    # Airy/roots/divided differences (model) vs displacement ODE + expm + stabilized
    # shooting (stroh): independent derivations, each converged to ~1e-12 of the peak
    # (measured); 1e-8 leaves room for rounding, far inside the 0.5 %.
    kw = params(name, -60.0, depth)
    got = prof(**kw)
    slab = make_slab(kw["tau"], kw["R"], kw["T"], kw["nu21"])
    ref = profiles_reference(T121, kmax=42.0 / (slab.decay * depth), n_nodes=4000, **kw)
    peak = np.abs(ref["nn"]).max()
    for c in COMPS:
        assert np.abs(got[c] - ref[c]).max() < 1e-8 * peak, c


@pytest.mark.parametrize("depth", [1.0, 0.6, 0.3])
@pytest.mark.parametrize("name", ["complex", "distinct", "isotropic"])
def test_force_balance_at_every_depth(name, depth):
    # int sigma_nn dt = cos(theta), int sigma_tn dt = sin(theta) (F0 = 1, t in units of
    # h). The profiles decay like exp(-~0.9 |t|/h): |t| <= 22 leaves < 1e-7 outside;
    # the trapezoid rule on a smooth decaying function with spacing <= depth/10 is
    # accurate to far better than that.
    theta = 35.0
    t = np.linspace(-22.0, 22.0, int(44.0 / min(0.05, depth / 10)) + 1)
    p = prof(t, **params(name, theta, depth))
    assert np.trapezoid(p["nn"], t) == pytest.approx(math.cos(math.radians(theta)), abs=2e-6)
    assert np.trapezoid(p["tn"], t) == pytest.approx(math.sin(math.radians(theta)), abs=2e-6)


def test_local_equilibrium_in_the_bulk():
    # d_n sigma_nn + d_t sigma_tn = 0 and d_n sigma_tn + d_t sigma_tt = 0, by centred
    # differences with steps e and 2e combined (Richardson) so the truncation is
    # O(e^4) ~ 1e-11; rounding of the profiles (~1e-13) over 2e is ~1e-10.
    kw = params("GG20", 20.0)
    t = np.linspace(-2.0, 2.0, 41)
    n0 = 0.6

    def residual(e):
        up, dn = prof(t, **{**kw, "depth": n0 - e}), prof(t, **{**kw, "depth": n0 + e})
        le, ri = prof(t - e, **{**kw, "depth": n0}), prof(t + e, **{**kw, "depth": n0})
        return ((dn["nn"] - up["nn"] + ri["tn"] - le["tn"]) / (2 * e),
                (dn["tn"] - up["tn"] + ri["tt"] - le["tt"]) / (2 * e))

    e = 2e-3
    (a1, a2), (b1, b2) = residual(e), residual(2 * e)
    scale = np.abs(prof(t, **kw)["nn"]).max()
    for r_e, r_2e in ((a1, b1), (a2, b2)):
        assert np.abs(r_e).max() > 1e-7 * scale          # the plain difference is O(e^2)
        assert np.abs((4 * r_e - r_2e) / 3).max() < 1e-8 * scale


def test_surface_limit_recovers_the_load():
    # Gaussian load of width w: at depth d << w, sigma_nn -> cos(theta) g(t),
    # sigma_tn -> sin(theta) g(t), with an error linear in d / w (measured: 0.7 d/w
    # of the peak for nn, 2.2 d/w for tn; bounds 3 d/w).
    w, theta = 0.05, -60.0
    t = np.linspace(-0.3, 0.3, 61)
    g = np.exp(-t**2 / (2 * w * w)) / (math.sqrt(2 * math.pi) * w)
    errs = []
    for d in (1e-4, 1e-5):
        p = prof(t, **params("GG20", theta, d), w_F=w)
        en = np.abs(p["nn"] - math.cos(math.radians(theta)) * g).max() / g.max()
        et = np.abs(p["tn"] - math.sin(math.radians(theta)) * g).max() / g.max()
        assert en < 3 * d / w and et < 3 * d / w
        errs.append(et)
    assert errs[0] / errs[1] > 5            # converging linearly in depth


def test_isotropic_semi_infinite_limit_is_boussinesq_flamant():
    # h -> infinity at fixed depth n: with xi = n/h, xi sigma h/F0 at t = xi u tends to
    # Flamant's (2/pi) (cos th, u; u, u^2)(cos th + u sin th)/(1 + u^2)^2. The rigid
    # bottom's correction is O(xi^3) for nn, O(xi^2) for tn, O(xi) for tt (measured:
    # 7e-7, 9e-5, 7e-3 at xi = 0.01).
    u = np.linspace(-4.0, 4.0, 81)
    errors = {}
    for xi in (0.02, 0.01):
        for theta in (0.0, 60.0):
            c, s = math.cos(math.radians(theta)), math.sin(math.radians(theta))
            p = prof(xi * u, **params("isotropic", theta, xi))
            base = 2 / math.pi * (c + s * u) / (1 + u**2) ** 2
            exact = {"nn": base, "tn": base * u, "tt": base * u**2}
            for k in COMPS:
                errors[xi, theta, k] = np.abs(xi * p[k] - exact[k]).max() / exact["nn"].max()
    for theta in (0.0, 60.0):
        assert errors[0.01, theta, "nn"] < 1e-5
        assert errors[0.01, theta, "tn"] < 2e-4
        assert errors[0.01, theta, "tt"] < 1e-2
        for k in COMPS:   # each error at least halves with xi
            assert errors[0.01, theta, k] < 0.55 * errors[0.02, theta, k]


@pytest.mark.parametrize("tau", [0.0, 90.0])
def test_parity_for_symmetric_axes_and_normal_load(tau):
    _, R, T, nu21 = MATERIALS["GG0"]
    p = prof(tau=tau, R=R, T=T, nu21=nu21, theta=0.0)
    scale = np.abs(p["nn"]).max()
    for c, sign in (("nn", 1), ("tn", -1), ("tt", 1)):
        np.testing.assert_allclose(p[c], sign * p[c][::-1], atol=1e-12 * scale)


@pytest.mark.parametrize("name", ["complex", "distinct", "double_root"])
def test_tau_plus_180_invariance(name):
    kw = params(name, 25.0, 0.7)
    a, b = prof(**kw), prof(**{**kw, "tau": kw["tau"] + 180.0})
    scale = np.abs(a["nn"]).max()
    for c in COMPS:
        np.testing.assert_allclose(a[c], b[c], atol=1e-12 * scale)


@pytest.mark.parametrize("name", ["complex", "distinct", "GG20"])
def test_mirror_symmetry(name):
    kw = params(name, 40.0, 0.8)
    a = prof(**kw)
    b = prof(-T121, **{**kw, "theta": -40.0, "tau": -kw["tau"]})
    scale = np.abs(a["nn"]).max()
    for c, sign in (("nn", 1), ("tn", -1), ("tt", 1)):
        np.testing.assert_allclose(a[c], sign * b[c], atol=1e-12 * scale)


@pytest.mark.parametrize("tau, T", [(0.0, 1.0), (125.0, 0.5), (70.0, 0.2)])
def test_continuous_across_the_double_root(tau, T):
    # R = sqrt(T) (1 + e): the profile is analytic in R, so the change is linear in e;
    # no jump at e = 0 from either side, and no loss of accuracy near it.
    R0 = math.sqrt(T)
    p0 = prof(tau=tau, R=R0, T=T, nu21=0.1, theta=-30.0)
    scale = np.abs(p0["nn"]).max()
    diffs = []
    for e in (1e-3, 1e-6, 1e-9, -1e-9, -1e-6, -1e-3):
        p = prof(tau=tau, R=R0 * (1 + e), T=T, nu21=0.1, theta=-30.0)
        d = max(np.abs(p[c] - p0[c]).max() for c in COMPS) / scale
        assert np.isfinite(d)
        assert d < 2 * abs(e) + 1e-12, (e, d)
        diffs.append(d)
    assert diffs[0] > 1e-5                 # the profiles do depend on R there


def test_no_nan_for_thin_responses_and_extreme_materials():
    t = np.linspace(-1.0, 1.0, 41)
    cases = [
        dict(tau=45.0, R=-0.095, T=0.01, nu21=0.0999),      # near both validity limits
        dict(tau=89.0, R=50.0, T=0.05, nu21=0.2),           # very different decay rates
        dict(tau=0.0, R=1.0, T=1.0, nu21=0.49),
        dict(tau=170.0, R=0.2, T=4.0, nu21=1.9),           # E2 > E1 is still a material
    ]
    for kw in cases:
        for depth in (1.0, 0.02):
            p = prof(t, theta=-90.0, depth=depth, **kw)
            assert all(np.all(np.isfinite(p[c])) for c in COMPS), (kw, depth)


def test_output_shape_follows_input():
    kw = params("complex", 10.0)
    p = prof(np.zeros((2, 3)), **kw)
    assert all(p[c].shape == (2, 3) for c in COMPS)
    assert prof(0.5, **kw)["nn"].shape == ()
    flat = prof(np.linspace(-1, 1, 6), **kw)
    np.testing.assert_allclose(prof(np.linspace(-1, 1, 6).reshape(2, 3), **kw)["tn"].ravel(),
                               flat["tn"], rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize("kw, words", [
    (dict(R=0.5, T=-0.1, nu21=0.0), "T must be positive"),
    (dict(R=0.5, T=0.0, nu21=0.0), "T must be positive"),
    (dict(R=-0.3, T=0.5, nu21=0.2), "G must be positive"),
    (dict(R=0.5, T=0.25, nu21=0.6), "nu21^2 < T"),
    (dict(R=float("nan"), T=0.5, nu21=0.1), "not finite"),
])
def test_invalid_material_names_the_condition(kw, words):
    with pytest.raises(ValueError, match=words.replace("^", r"\^")):
        response_profiles(T121, tau=0.0, theta=0.0, **kw)
    with pytest.raises(ValueError, match=words.replace("^", r"\^")):
        moduli(**kw)


@pytest.mark.parametrize("kw", [dict(theta=91.0), dict(theta=0.0, depth=0.0),
                                dict(theta=0.0, depth=1.5), dict(theta=0.0, w_F=-1.0)])
def test_out_of_range_arguments(kw):
    with pytest.raises(ValueError):
        response_profiles(T121, tau=0.0, R=1.0, T=1.0, nu21=0.2, **kw)


def test_moduli_round_trip_and_definitions():
    rng = np.random.default_rng(3)
    for _ in range(50):
        T = rng.uniform(0.05, 1.0)
        nu21 = rng.uniform(-0.9, 0.9) * math.sqrt(T)
        R = rng.uniform(-nu21 + 1e-3, 5.0)
        m = moduli(R, T, nu21)
        # the definitions of Eq. defTandR, with E1 = 1
        E2, G, nu12 = m["E2_over_E1"], m["G_over_E1"], m["nu12"]
        assert T == pytest.approx(E2) and nu12 / 1.0 == pytest.approx(nu21 / E2)
        assert R == pytest.approx(0.5 * E2 * (1 / G - nu12 - nu21 / E2))
        back = moduli_inverse(G, E2, nu21)
        assert back["R"] == pytest.approx(R, rel=1e-12, abs=1e-12)
        assert back["T"] == pytest.approx(T, rel=1e-12) and back["nu21"] == nu21


def test_table1_rows_are_valid_materials():
    for (alpha, prep), row in TABLE1.items():
        p = table1_parameters(alpha, prep)
        m = moduli(p["R"], p["T"], p["nu21"])
        assert m["G_over_E1"] == pytest.approx(row["G_over_E1"])
        assert 1 - m["nu12"] * m["nu21"] > 0
        prof_ = prof(tau=p["tau"], R=p["R"], T=p["T"], nu21=p["nu21"], theta=0.0)
        assert np.all(np.isfinite(prof_["nn"])) and prof_["nn"].max() > 0


def test_elastic_stands_alone():
    # the package imports neither the DEM nor the response module (DESIGN.md)
    import subprocess
    import sys
    code = ("import sys, incline.elastic, incline.elastic.fit, incline.elastic.cli; "
            "bad = [m for m in sys.modules if m.startswith(('incline.dem', 'incline.response'))]; "
            "print(bad); sys.exit(1 if bad else 0)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
