"""The adaptive alpha_c scan and the study's angles as fractions of alpha_c: the round
function (bracket, bisection, widening, a preparation with no static layer), fractions to
angles, the config's refusals, the smoke DAG in dry run, and one real tiny scan through
Snakemake whose study angles come from it."""
from __future__ import annotations

import json
import math

import pytest

from incline.prepare.alpha_c import next_angles, scan_round, snap
from incline.workflow.design import alphas_from_fractions, check_fractions
from incline.workflow.settings import angles_choice

from test_workflow import copy_workflow, job_counts, snakemake, snakemake_installed

R = dict(resolution=0.25, grid=0.25)


def counts_of(f_by_alpha, seeds=4):
    """{alpha: (n_static, n_runs)} from {alpha: static fraction}."""
    return {a: (round(f * seeds), seeds) for a, f in f_by_alpha.items()}


def test_bisection_halves_the_crossing_until_resolution():
    """A sharp transition at 17.1 deg (every seed static below, none above) bracketed by
    14 and 26: each round adds the midpoint of the crossing; the scan stops when the
    crossing's two angles are 0.25 deg apart, after log2(12 / 0.25) ~ 6 rounds, and
    alpha_c from the angles lies within that final bracket."""
    true = 17.1
    counts = counts_of({14: 1.0, 26: 0.0})
    rounds = 0
    while True:
        nxt, status, widened = next_angles(counts, **R, round_index=rounds, max_rounds=20)
        assert widened == []
        if not nxt:
            break
        assert len(nxt) == 1 and nxt[0] == snap(nxt[0], 0.25)
        counts.update(counts_of({a: float(a < true) for a in nxt}))
        rounds += 1
    assert status == "converged"
    assert 5 <= rounds <= 7
    static = max(a for a, (s, n) in counts.items() if s == n)
    flowing = min(a for a, (s, n) in counts.items() if s == 0)
    assert static < true < flowing and flowing - static <= 0.25


def test_partial_fractions_bisect_the_half_crossing():
    """Seeds disagree: the bisection follows the crossing of 1/2, not the all-static end."""
    nxt, status, _ = next_angles(counts_of({14: 1.0, 16: 0.75, 18: 0.25, 26: 0.0}), **R)
    assert status == "running" and nxt == [17.0]


def test_widening_when_the_bracket_holds_no_transition():
    """Every seed flowing at both ends: widen down by the bracket's width; every seed static:
    widen up, and never beyond the last grid angle below 45 deg; both said in `widened`."""
    nxt, status, widened = next_angles(counts_of({14: 0.0, 26: 0.0}), **R)
    assert nxt == [2.0] and widened == ["low"] and status == "running"
    nxt, status, widened = next_angles(counts_of({14: 1.0, 26: 1.0}), **R)
    assert nxt == [38.0] and widened == ["high"]
    nxt, _, widened = next_angles(counts_of({14: 1.0, 38: 1.0}), **R)
    assert nxt == [44.75] and widened == ["high"]
    assert max(nxt) < 45
    nxt, status, _ = next_angles(counts_of({14: 1.0, 38: 1.0, 44.75: 1.0}), **R)
    assert nxt == [] and status == "no_flowing"


def test_no_static_layer_at_any_angle_is_recorded():
    """Widened down to 0 deg and still nothing static: status no_static, alpha_c None (the
    study then gives the preparation no angles)."""
    state = scan_round(None, [(14, 0, "flowing"), (26, 0, "flowing")], prep="RL",
                       round_index=0, **R)
    assert state["next"] == [2.0] and state["widened"] == ["round 0: low"]
    state = scan_round(state, [(2, 0, "flowing")], prep="RL", round_index=1, **R)
    assert state["next"] == [0.0]
    state = scan_round(state, [(0, 0, "flowing")], prep="RL", round_index=2, **R)
    assert state["status"] == "no_static" and state["next"] == []
    assert state["alpha_c"] is None
    json.dumps(state)  # the checkpoint writes it as JSON
    assert alphas_from_fractions(state["alpha_c"], [0, 0.5], 0.25) == []


def test_max_rounds_stops_the_scan():
    nxt, status, _ = next_angles(counts_of({14: 1.0, 26: 0.0}), **R, round_index=2, max_rounds=3)
    assert nxt == [] and status == "max_rounds"


def test_scan_round_accumulates_counts_and_alpha_c():
    s0 = scan_round(None, [(14, 0, "static"), (14, 1, "static"), (26, 0, "flowing"),
                           (26, 1, "flowing")], prep="GG", round_index=0, **R)
    assert s0["counts"] == {"14": [2, 2], "26": [0, 2]} and s0["next"] == [20.0]
    s1 = scan_round(s0, [(20, 0, "static"), (20, 1, "flowing")], prep="GG", round_index=1, **R)
    assert s1["counts"]["20"] == [1, 2]
    # f = 1/2 at 20 and 0 at 26: the crossing is interpolated at 20
    assert s1["alpha_c"] == pytest.approx(20.0)
    assert s1["next"] == [23.0]


def test_fractions_to_angles_round_down_to_the_grid():
    """0.98 x 15.6 = 15.288 -> 15.25 (never at or above alpha_c); duplicates dropped."""
    assert alphas_from_fractions(15.6, [0, 0.2, 0.5, 0.98, 0.99], 0.25) == [
        "0", "3", "7.75", "15.25"]
    assert alphas_from_fractions(20.0, [0.5], 0.25) == ["10"]
    assert alphas_from_fractions(math.nan, [0.5], 0.25) == []


@pytest.mark.parametrize("bad, key", [
    ([0, 1.0], "alpha_fractions[1]"), ([-0.1], "alpha_fractions[0]"),
    ({"GG": [0.5], "RL": [1.2]}, "alpha_fractions.RL[0]"),
])
def test_fractions_outside_unit_interval_are_refused(bad, key):
    with pytest.raises(ValueError, match=r"in \[0, 1\)") as exc:
        check_fractions(bad, ["GG", "RL"])
    assert key in str(exc.value)


def test_angles_and_fractions_one_or_the_other():
    with pytest.raises(ValueError, match="both alphas and alpha_fractions"):
        angles_choice({"alphas": [0], "alpha_fractions": [0.5]}, {}, "scales.x")
    # a top-level choice replaces the scale's other one
    assert "alpha_fractions" not in angles_choice({"alpha_fractions": [0.5]}, {"alphas": [1]}, "s")
    assert "alphas" not in angles_choice({"alphas": [0]}, {"alpha_fractions": [0.5]}, "s")


@pytest.fixture(scope="module")
def wf(tmp_path_factory):
    return copy_workflow(tmp_path_factory.mktemp("scan"))


@pytest.mark.usefixtures(snakemake_installed.__name__)
class TestWorkflow:
    def test_smoke_dry_run_starts_with_round_zero(self, wf):
        out = snakemake(wf, "-n", "--cores", "2")
        counts = job_counts(out.stdout + out.stderr)
        # round 0: each bracket (2 angles) x 2 seeds x 3 preparations; later rounds wait
        assert counts["prepare_scan"] == 12
        assert counts["alpha_c_round"] == 3
        assert counts["alpha_c"] == 3

    @pytest.mark.parametrize("override, message", [
        ("alpha_fractions=[0,1]", r"alpha_fractions\[1\] = 1"),
        ("alpha_fractions=[0.5,-0.2]", r"alpha_fractions\[1\] = -0.2"),
        ("alpha_fractions={GG: [0.5]}", r"gives no fractions for preparation\(s\) \['RL', 'AV'\]"),
    ])
    def test_bad_fractions_refused_before_any_job(self, wf, override, message):
        import re

        out = snakemake(wf, "-n", "--cores", "2", "--config", override, check=False)
        assert out.returncode != 0
        assert re.search(message, out.stdout + out.stderr), out.stderr[-2000:]
        assert "[0, 1)" in out.stdout + out.stderr or "no fractions" in out.stdout + out.stderr


TINY = [
    "preps=[RL]", "alpha_fractions=[0, 0.5]", "seeds=[0]", "n_grains=60", "aspect=0.5",
    # n_grains, aspect, max_time null: the study's (the smoke scale sets the scan's N)
    "max_time=100", "alpha_c={preps: [RL], alphas: [10, 30], seeds: [0], resolution: 10,"
    " max_rounds: 3, n_grains: null, aspect: null, max_time: null}",
]


@pytest.mark.slow
@pytest.mark.usefixtures(snakemake_installed.__name__)
def test_tiny_scan_runs_and_sets_the_study_angles(tmp_path):
    """A real scan through Snakemake (RL, N = 60, the study's N): round 0 at 10 and 30 deg,
    round 1 at the midpoint 20, then converged (10 deg apart); alpha_c/RL.nc records the
    status; the study's layers are at 0 and 0.5 alpha_c rounded down to 0.25 deg."""
    from incline.io import read_netcdf

    wf = copy_workflow(tmp_path)
    res = wf / "results/smoke"
    snakemake(wf, "--cores", "2", "--config", *TINY, "--",
              "results/smoke/alpha_c/RL.nc", "results/smoke/layers/outcomes.nc")
    r0 = json.loads((res / "alpha_c/rounds/RL/round0.json").read_text())
    assert set(r0["counts"]) == {"10", "30"}
    last = max(res.glob("alpha_c/rounds/RL/round*.json"), key=lambda p: int(p.stem[5:]))
    state = json.loads(last.read_text())
    assert state["next"] == [] and state["status"] in ("converged", "no_static", "no_flowing")
    ac = read_netcdf(res / "alpha_c/RL.nc")
    assert ac.attrs["scan_status"] == state["status"]
    assert ac.attrs["scan_rounds"] == state["round"] + 1
    assert ac.attrs["scan_n_grains"] == 60 and ac.attrs["scan_aspect"] == 0.5
    # every scan layer has the study's N
    scan_layers = list(res.glob("alpha_c/layers/RL/alpha*/seed0.nc"))
    assert len(scan_layers) == len(state["counts"])
    for f in scan_layers:
        assert read_netcdf(f).attrs["n_grains"] == 60, f
    expected = alphas_from_fractions(state["alpha_c"], [0, 0.5], 0.25)
    got = sorted(p.name[5:] for p in (res / "layers/RL").glob("alpha*"))
    assert got == sorted(expected)
    if state["alpha_c"] is not None:
        assert float(ac["alpha_c"].sel(prep="RL")) == pytest.approx(state["alpha_c"])
        assert expected[0] == "0" and 0 < float(expected[1]) <= 0.5 * state["alpha_c"]


def test_null_in_a_config_mapping_resets_a_key():
    """`--config 'alpha_c={n_grains: null}'`: the scan's N back to the study's default."""
    from incline.workflow.settings import typed

    assert typed({"n_grains": "null", "a": ["~", "x"]}) == {"n_grains": None, "a": [None, "x"]}
