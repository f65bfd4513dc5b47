"""How a layer is arrested (issue 19): the AV arrest modes (av_arrest, av_quench_gamma) and
GG drops under the layer's own dynamics (gg_dynamics)."""
import numpy as np
import pytest

from incline.errors import InputError
from incline.prepare import PrepareConfig, prepare_layer
from incline.prepare import avalanche as AV
from incline.prepare import grain_by_grain as GG
from test_prepare import N, _check_static
from test_prepare_gg_drops import _flying_grain_deposit

MODES = ("damp_release", "zero_velocities", "until_static")


def test_at_rest_keeps_the_state_and_zeroes_every_velocity():
    """The zero_velocities arrest: positions, image counters, springs, time and step kept
    bit for bit, velocities and spins 0, so the kinetic energy is 0."""
    cfg = PrepareConfig(prep="AV", alpha=0.0, n_grains=100)
    dep, g, b, c = _flying_grain_deposit(cfg)
    sim = dep.simulation(cfg.model(), 0.0)
    sim.run(300)                                  # b flies, g lands: springs and velocities
    rest = AV.at_rest(sim)
    assert sim.kinetic_energy() > 1.0 and rest.kinetic_energy() == 0.0
    for a in ("x", "y", "img", "radius", "mass", "fixed"):
        np.testing.assert_array_equal(getattr(rest, a), getattr(sim, a))
    for u, v in zip(rest.springs(), sim.springs()):
        np.testing.assert_array_equal(u, v)
    assert len(sim.springs()[0]) > 0 and (rest.time, rest.step) == (sim.time, sim.step)


@pytest.mark.parametrize("mode", MODES)
def test_every_av_arrest_gives_a_balanced_static_layer_below_alpha_c(mode):
    ds = prepare_layer(PrepareConfig(prep="AV", alpha=10.0, n_grains=N, seed=2, av_arrest=mode))
    _check_static(ds)
    a = ds.attrs
    assert a["prep_av_arrest"] == mode and a["info_release_checks"] >= 1
    if mode == "zero_velocities":     # the flow's kinetic energy, then none at the tilt
        assert a["info_ke_arrested_from"] > 0.1 and a["info_ke_quenched"] == 0.0
        assert a["info_t_switch"] >= a["prep_release_time"] - 1e-9
    if mode == "until_static":        # damped to the static criterion before the release
        assert a["info_ke_quenched"] < a["prep_ke_tol"]


@pytest.mark.parametrize("mode", MODES)
def test_no_av_arrest_holds_a_layer_far_above_alpha_c(mode):
    """The release check is the definition of static: at 32 deg every arrest ends flowing."""
    ds = prepare_layer(PrepareConfig(prep="AV", alpha=32.0, n_grains=N, seed=1, max_time=60.0,
                                     av_arrest=mode, flow_detect="off"))
    assert ds.attrs["outcome"] == "flowing"
    assert ds.attrs["info_t_settle"] == pytest.approx(60.0, abs=0.1)


def test_av_quench_gamma_zero_is_gamma_relax_and_a_stronger_one_differs():
    kw = dict(prep="AV", alpha=10.0, n_grains=N, seed=2)
    base = prepare_layer(PrepareConfig(**kw))
    same = prepare_layer(PrepareConfig(av_quench_gamma=2.0, **kw))
    strong = prepare_layer(PrepareConfig(av_quench_gamma=20.0, **kw))
    np.testing.assert_array_equal(base["x"].values, same["x"].values)
    assert strong.attrs["info_ke_quenched"] < base.attrs["info_ke_quenched"]


def test_bad_arrest_options_are_refused_naming_the_field():
    for kw, field in ((dict(av_arrest="brake"), "av_arrest"), (dict(gg_dynamics="free"), "gg_dynamics"),
                      (dict(av_quench_gamma=-1.0), "av_quench_gamma"),
                      (dict(gg_shell=1.2), "gg_shell")):
        with pytest.raises(InputError, match=field):
            PrepareConfig(prep="GG", n_grains=N, **kw).validate()


def test_gg_own_dynamics_drop_is_undamped_until_the_switch():
    """gg_dynamics="own": the drop's chunks run without global damping (bit for bit a run at
    gamma = 0) while the kinetic energy per mobile grain is >= ke_switch, then with gg_gamma
    to the drop criterion (full scheme: one simulation of the whole deposit)."""
    cfg = PrepareConfig(prep="GG", alpha=0.0, n_grains=100, gg_scheme="full", gg_dynamics="own")
    dep, g, b, c = _flying_grain_deposit(cfg)
    ref = dep.simulation(cfg.model(), cfg.alpha)
    crit = GG.drop_criterion(cfg)
    stats = {k: 0 for k in GG.COUNTERS}
    settled, t_drop, steps = GG._relax_drop(dep, g, cfg, crit, stats)
    assert settled
    undamped = 0
    while True:
        gamma = cfg.gg_gamma if undamped < 0 else 0.0
        if ref.run(GG.CHUNK, gamma=gamma, criterion=crit)[0] == "static":
            break
        if undamped >= 0:
            undamped += 1
            if ref.kinetic_energy() / np.sum(ref.fixed == 0) < cfg.ke_switch:
                undamped = -undamped
    assert -undamped >= 2 and ref.step == steps    # b bounced for chunks before the switch
    np.testing.assert_array_equal(ref.x, dep.x[:dep.n])
    np.testing.assert_array_equal(ref.vy, dep.vy[:dep.n])


def test_gg_own_dynamics_gives_a_balanced_static_layer():
    ds = prepare_layer(PrepareConfig(prep="GG", alpha=10.0, n_grains=N, seed=1, gg_dynamics="own"))
    _check_static(ds)
    damped = prepare_layer(PrepareConfig(prep="GG", alpha=10.0, n_grains=N, seed=1))
    assert not np.array_equal(ds["x"].values, damped["x"].values)
