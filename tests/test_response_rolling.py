"""Responses and micro of a layer with rolling resistance (issue 19 item 5; docs/dem.md,
docs/micro.md): the rolling spring's rotational stiffness between the two grains, the
rolling limit ("sliding in rolling") in the linear, Coulomb-corrected and incremental
responses, per-grain force AND torque balance of every response, the linear solve as the
DEM's small-load limit, and the redundancy count of micro."""
import numpy as np
import pytest

from incline.contact_law import Rolling
from incline.micro.analysis import analyse_layer
from incline.prepare import PrepareConfig, prepare_layer
from incline.response.api import respond
from incline.response.incremental import NEAR_GAP, path_response
from incline.response.linear import LinearResponse

MU_R = 0.05


@pytest.fixture(scope="module")
def layer():
    # RL, N = 150, alpha = 10, mu_r = 0.05 (1 s): static, rolling mobilisation up to ~0.9,
    # no contact at its rolling limit (the relaxation leaves none)
    lay = prepare_layer(PrepareConfig(prep="RL", alpha=10.0, n_grains=150, seed=1, aspect=0.25,
                                      rolling_friction=MU_R))
    assert lay.attrs["outcome"] == "static" and lay.attrs["rolling_friction"] == MU_R
    return lay


@pytest.fixture(scope="module")
def limited(layer):
    """The layer with a third of its contacts put at their rolling limit (M = sign(M)
    mu_r R_eff fn): a layer for the limit branch (no longer in exact equilibrium; the
    responses only need its forces for the tangent stiffness)."""
    lay = layer.copy(deep=True)
    ro = Rolling.of_layer(lay, lay.contact_i.values, lay.contact_j.values, lay.radius.values)
    pick = (np.arange(lay.sizes["contact"]) % 3 == 0) & (lay.fn.values > 0)
    mr = lay.mr.values.copy()
    mr[pick] = np.where(mr[pick] >= 0, 1.0, -1.0) * ro.limit(lay.fn.values)[pick]
    lay["mr"].values[:] = mr
    return lay


def _imbalance(lr, ch, F):
    """Per mobile grain: (force, torque) left by the contact changes and the load F (ndof,):
    force on j dF = dfn n + dft t (static frame), -dF on i; torque on each of i and j
    -R dft_spring, plus dmr on j and -dmr on i."""
    n = np.column_stack([lr.nx, lr.ny]); t = np.column_stack([-lr.ny, lr.nx])
    dF = ch["dfn"][:, None] * n + ch["dft"][:, None] * t
    N = lr.x.size
    net = np.zeros((N, 3))
    np.add.at(net[:, :2], lr.cj, dF); np.add.at(net[:, :2], lr.ci, -dF)
    np.add.at(net[:, 2], lr.ci, -lr.R[lr.ci] * ch["dft_spring"] - ch["dmr"])
    np.add.at(net[:, 2], lr.cj, -lr.R[lr.cj] * ch["dft_spring"] + ch["dmr"])
    keep = lr.dof >= 0
    net[keep] += F.reshape(-1, 3)
    return net[keep]


def _load(lr, theta, F0):
    """F0 (sin theta, -cos theta) on the mobile grain nearest to 2.5 <d> below the top."""
    mob = np.flatnonzero(lr.dof >= 0)
    g = int(mob[np.argmin(np.abs(lr.y[mob] - (lr.y[mob].max() - 2.5)))])
    F = np.zeros(lr.ndof)
    a = np.deg2rad(theta)
    F[lr.dof[g]] = F0 * np.sin(a); F[lr.dof[g] + 1] = -F0 * np.cos(a)
    return F


@pytest.mark.parametrize("which", ["layer", "limited"])
def test_linear_and_coulomb_corrected_responses_balance_forces_and_torques(which, request):
    ds = request.getfixturevalue(which)
    lr = LinearResponse(ds)
    assert lr.roll is not None
    if which == "limited":
        assert lr.rolling.sum() > 50                 # the limit branch is exercised
    else:
        assert lr.rolling.sum() == 0
    for theta in (0.0, 60.0):
        F = _load(lr, theta, 1.0)
        u, res = lr.solve(F)
        ch = lr.contact_changes(u)
        assert res < 1e-10
        assert np.abs(_imbalance(lr, ch, F)).max() < 1e-9
        # rolling-limited contacts follow their limit: dM = sign(M) mu_r R_eff dfn
        rl = lr.rolling
        np.testing.assert_allclose(ch["dmr"][rl], lr.rsign[rl] * lr.roll.m_coef[rl]
                                   * ch["dfn_spring"][rl], rtol=1e-12, atol=1e-15)
        # the active-set correction (rolling states classified too) converges to an
        # admissible state that balances as well
        F = _load(lr, theta, 1.0)
        c1, r1, st, it, status = lr.solve_coulomb(F, 20)
        assert status == 0 and (st.rolling & ~lr.rolling).sum() > 0
        assert np.abs(_imbalance(lr, c1, F)).max() < 1e-9
        m_end = lr.roll.mr + c1["dmr"]
        fn_end = lr.fn + c1["dfn_spring"]
        on = st.active
        assert np.all(np.abs(m_end[on]) <= lr.roll.m_coef[on] * fn_end[on] * (1 + 1e-9) + 1e-12)
        np.testing.assert_allclose(np.abs(m_end[st.rolling]),
                                   lr.roll.m_coef[st.rolling] * fn_end[st.rolling], rtol=1e-9)
    # the rolling springs stiffen the rotations: K differs from the same layer without them
    plain = ds.copy()
    plain.attrs = {k: v for k, v in ds.attrs.items() if k not in ("rolling_friction", "kr")}
    K0 = LinearResponse(plain).K
    assert abs(lr.K - K0).max() > 1.0


def test_incremental_path_reaches_rolling_limits_and_ends_balanced_and_admissible(layer):
    lr = LinearResponse(layer, eps=0.0, near_gap=NEAR_GAP)
    for theta in (0.0, 60.0):
        F0 = 3.0
        F = _load(lr, theta, F0)
        ch, info = path_response(lr, F)
        assert info["status"] == 0 and info["unresolved"] == 0
        assert info["n_rolled"] > 0                 # contacts reached their rolling limit
        assert np.abs(_imbalance(lr, ch, F)).max() < 1e-8 * F0
        fn_end = lr.fn + ch["dfn_spring"]
        m_end = lr.roll.mr + ch["dmr"]
        assert np.all(np.abs(m_end) <= lr.roll.m_coef * np.maximum(fn_end, 0) * (1 + 1e-9) + 1e-12)


def test_linear_response_is_the_dem_small_load_limit_with_rolling_resistance(layer):
    """At F0 = 0.01 nothing slides, rolls at its limit, opens or closes: the DEM relaxation
    (method dynamic, the DEM with the layer's rolling springs) and the linear solve agree
    load by load; the linear solve without the rolling stiffness does not (measured: 0.017 %
    against 29 % of the sigma_nn peak)."""
    kw = dict(thetas=[0.0, 60.0], n_loads=2, seed=0, F0=0.01)
    dyn = respond(layer, method="dynamic", **kw)
    lin = respond(layer, method="linear", **kw)
    plain = layer.copy()
    plain.attrs = {k: v for k, v in layer.attrs.items() if k not in ("rolling_friction", "kr")}
    lin0 = respond(plain, method="linear", **kw)
    assert (dyn.n_slid.values == 0).all() and (dyn.n_opened.values == 0).all()
    d, a, b = dyn.sigma.values, lin.sigma.values, lin0.sigma.values
    rel = lambda x: (np.abs(x - d).max(axis=(-2, -1)) / np.abs(d[..., 0, :]).max(axis=-1)).max()
    assert rel(a) < 0.01
    assert rel(b) > 3 * rel(a)


def test_micro_counts_rolling_moments_in_the_redundancy(layer, limited):
    m = analyse_layer(layer)
    p = analyse_layer(limited)
    n_c, N = int(m.n_c), int(m.n_grains)
    assert int(m.n_r) == 0 and int(p.n_r) > 50
    assert float(m.S) == pytest.approx((3 * n_c - int(m.n_s)) / (3 * N), rel=1e-14)
    assert float(p.S) == pytest.approx((3 * n_c - int(p.n_s) - int(p.n_r)) / (3 * N), rel=1e-14)
    assert 0 < float(m.rolling_mobilisation_mean) < 1
    # a layer without rolling resistance has no rolling variables and the 2-unknown count
    plain = layer.copy()
    plain.attrs = {k: v for k, v in layer.attrs.items() if k not in ("rolling_friction", "kr")}
    q = analyse_layer(plain)
    assert "n_r" not in q and float(q.S) == pytest.approx((2 * n_c - int(q.n_s)) / (3 * N))


def test_incremental_path_is_the_ramped_dem_response_with_rolling_limits(layer):
    """At F0 = 1 contacts reach their rolling limit on the path (n_rolled > 0): the
    incremental path against the DEM with the load ramped over 50 time units (its
    quasi-static relaxation, the layer's rolling springs and limits in the contact law).
    Measured: at most 0.12 % of the sigma_nn peak (per load, theta 0 / 60)."""
    kw = dict(thetas=[0.0, 60.0], n_loads=2, seed=0)
    inc = respond(layer, method="incremental", **kw)
    ramped = respond(layer, method="dynamic", ramp_time=50.0, **kw)
    assert (inc.path_status.values == 0).all() and inc.n_rolled.values.sum() > 0
    r = ramped.sigma.values
    rel = (np.abs(inc.sigma.values - r).max(axis=(-2, -1)) / np.abs(r[..., 0, :]).max(axis=-1))
    assert rel.max() < 0.01


def test_layer_contract_balances_torques_with_the_rolling_moments(layer):
    from incline.datasets.layer import grain_imbalance, validate
    validate(layer, require_static=True)            # what every command reading it checks
    mob = layer.fixed.values == 0
    _, t = grain_imbalance(layer)
    _, t0 = grain_imbalance(layer.drop_vars("mr"))
    assert t[mob].max() < 1e-4 < t0[mob].max()     # the moments are needed for the balance
