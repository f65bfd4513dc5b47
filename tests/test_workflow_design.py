"""The workflow's choices (incline.workflow.design) and its reading of the config
(incline.workflow.settings), as plain functions: which layers get a fit, which layer each
figure draws, the load batches, the angles per preparation, the command-line options."""
from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from incline.workflow import design, settings

PREPS = ["RL", "GG", "AV"]
SEEDS = ["0", "1"]
ALPHAS = {"RL": ["0", "10", "20"], "GG": ["0", "10", "20"], "AV": ["0", "10", "20"]}


def table(static):
    """An outcome table where exactly the (prep, alpha, seed) listed are static."""
    out = {(p, a, s): "flowing" for p in PREPS for a in ALPHAS[p] for s in SEEDS}
    out.update({k: "static" for k in static})
    return out


def test_afmt_is_the_alpha_wildcard():
    assert [design.afmt(a) for a in (0, 15.0, "20.5", 17.25)] == ["0", "15", "20.5", "17.25"]


def test_alphas_by_prep_list_and_mapping():
    assert design.alphas_by_prep([0, 10.0], ["GG", "RL"]) == {"GG": ["0", "10"], "RL": ["0", "10"]}
    got = design.alphas_by_prep({"GG": [0, 5], "RL": [2.5], "AV": [1]}, ["GG", "RL"])
    assert got == {"GG": ["0", "5"], "RL": ["2.5"]}
    with pytest.raises(ValueError, match=r"gives no angles for preparation\(s\) \['RL'\]"):
        design.alphas_by_prep({"GG": [0]}, ["GG", "RL"])


@pytest.mark.parametrize("n_loads, batch, size, batches", [
    (3, 2, 2, ["0", "1"]), (4, 2, 2, ["0", "1"]), (5, None, 5, ["0"]), (5, 0, 5, ["0"]),
    (1, 7, 7, ["0"]), (20, 3, 3, [str(b) for b in range(7)]),
])
def test_load_batches_cover_every_load_once(n_loads, batch, size, batches):
    assert design.load_batches(n_loads, batch) == (size, batches)
    covered = [i for b in batches for i in range(int(b) * size, min((int(b) + 1) * size, n_loads))]
    assert covered == list(range(n_loads))


def test_outcome_table_from_an_outcomes_dataset():
    ds = xr.Dataset({"layer_prep": ("layer", np.array(["GG", "RL"])),
                     "layer_alpha": ("layer", np.array([0.0, 17.25])),
                     "layer_seed": ("layer", np.array([3, 0])),
                     "layer_outcome": ("layer", np.array(["static", "flowing"]))})
    assert design.outcome_table(ds) == {("GG", "0", "3"): "static", ("RL", "17.25", "0"): "flowing"}


def test_static_seeds_and_pairs():
    t = table([("RL", "10", "1"), ("RL", "10", "0"), ("AV", "0", "1")])
    assert design.static_seeds(t, SEEDS, "RL", "10") == ["0", "1"]     # the config's order
    assert design.static_seeds(t, SEEDS, "GG", "10") == []
    assert design.static_seeds({}, SEEDS, "RL", "10") == []            # layer not in the table
    assert design.static_pairs(t, PREPS, ALPHAS, SEEDS) == [("RL", "10"), ("AV", "0")]


def test_figure_1_is_gg_at_its_smallest_static_angle():
    t = table([("GG", "20", "1"), ("GG", "10", "1"), ("GG", "10", "0"), ("RL", "0", "0")])
    assert design.snapshot_layer(t, PREPS, ALPHAS, SEEDS) == ("GG", "10", "0")


def test_figure_1_falls_back_to_the_first_preparation_with_a_static_layer():
    t = table([("AV", "0", "1"), ("RL", "20", "0")])
    assert design.snapshot_layer(t, PREPS, ALPHAS, SEEDS) == ("RL", "20", "0")
    # angles compared as numbers, not as strings ("5" < "10")
    alphas = {"RL": ["10", "5"], "GG": [], "AV": []}
    t = {("RL", "10", "0"): "static", ("RL", "5", "0"): "static"}
    assert design.snapshot_layer(t, PREPS, alphas, SEEDS) == ("RL", "5", "0")
    assert design.sliding_layer(t, PREPS, alphas, SEEDS) == ("RL", "10", "0")


def test_figure_6d_is_av_at_its_largest_static_angle():
    t = table([("AV", "0", "0"), ("AV", "10", "1"), ("GG", "20", "0")])
    assert design.sliding_layer(t, PREPS, ALPHAS, SEEDS) == ("AV", "10", "1")
    t = table([("GG", "20", "0"), ("RL", "10", "0")])
    assert design.sliding_layer(t, PREPS, ALPHAS, SEEDS) == ("RL", "10", "0")


def test_no_static_layer_no_figure_layer():
    t = table([])
    assert design.snapshot_layer(t, PREPS, ALPHAS, SEEDS) is None
    assert design.sliding_layer(t, PREPS, ALPHAS, SEEDS) is None
    assert design.static_pairs(t, PREPS, ALPHAS, SEEDS) == []


def test_collect_options():
    given = {"profiles": ["p/a.nc", "p/b.nc"], "fits": ["f/a.nc"],
             "snapshot_layer": "L.nc", "snapshot_micro": "M.nc", "micro": ["ignored.nc"]}
    assert design.collect_options(given) == \
        "--profiles p/a.nc p/b.nc --fits f/a.nc --snapshot L.nc M.nc"
    assert design.collect_options({"profiles": []}) == "--profiles"
    assert design.collect_options({}) == ""


def test_typed_reads_back_config_scalars():
    got = settings.typed({"a": ["1", "2.5", "true", "x"], "b": {"c": "0"}, "d": "[1"})
    assert got == {"a": [1, 2.5, True, "x"], "b": {"c": 0}, "d": "[1"}
    assert settings.typed("3") == 3 and settings.typed(4) == 4


def test_merge_is_key_by_key_and_copies():
    base = {"a": {"x": 1, "y": [1, 2]}, "b": 1}
    out = settings.merge(base, {"a": {"y": [3]}, "c": 2})
    assert out == {"a": {"x": 1, "y": [3]}, "b": 1, "c": 2}
    out["a"]["x"] = 99
    assert base["a"]["x"] == 1


def test_cli_options():
    assert settings.cli_options({"max_time": 100, "gg_scheme": "local", "flag": True,
                                 "off": False, "none": None, "r_range": [0.5, 2]}) == \
        "--flag --gg-scheme local --max-time 100 --r-range 0.5 2"


def test_prepare_options_and_their_check():
    P = {"prepare_options": {"gg_scheme": "local"}, "mu": 0.5, "kn": 1000.0}
    assert settings.prepare_options(P, 300, 2.0, 50) == \
        "--aspect 2.0 --gg-scheme local --kn 1000.0 --max-time 50 --mu 0.5 --n-grains 300"
    settings.check_prepare_options(P, "GG", 300, 2.0)
    with pytest.raises(ValueError, match=r"unknown option\(s\) \['bogus'\]"):
        settings.check_prepare_options({**P, "prepare_options": {"bogus": 1}}, "GG", 300, 2.0)
    with pytest.raises(ValueError, match="n_grains"):
        settings.check_prepare_options(P, "GG", 30, 0.2)      # a layer too thin


def test_source_hash_follows_the_code(tmp_path, monkeypatch):
    pkg = tmp_path / "hashpkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("from . import a\n")
    (pkg / "a.py").write_text("x = 1\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    h_pkg, h_mod = settings.source_hash("hashpkg"), settings.source_hash("hashpkg.a")
    assert len(h_pkg) == 16 and h_pkg != h_mod
    (pkg / "a.py").write_text("x = 2\n")
    assert settings.source_hash("hashpkg") != h_pkg
    assert settings.source_hash("hashpkg.a") != h_mod


def test_cli_options_are_shell_words():
    """Every config value is one shell word: shell syntax in a value stays literal text, a
    space does not split it, numbers are written as they are (so the commands, and the
    jobs' params, of ordinary configs do not change)."""
    import shlex

    opts = {"evil": "$(touch pwned)", "spaced": "a b", "many": [1, "x;y"], "n": 0.5,
            "flag": True, "off": False}
    text = settings.cli_options(opts)
    assert shlex.split(text) == ["--evil", "$(touch pwned)", "--flag", "--many", "1", "x;y",
                                 "--n", "0.5", "--spaced", "a b"]
    assert settings.cli_options({"max_time": 150, "mu": 0.5}) == "--max-time 150 --mu 0.5"


def test_check_finite_names_the_key():
    with pytest.raises(ValueError, match=r"scales\.paper\.thetas\[1\] = nan"):
        settings.check_finite({"scales": {"paper": {"thetas": [0.0, float("nan")]}}}, "")
    with pytest.raises(ValueError, match=r"mu = inf"):
        settings.check_finite({"mu": float("inf")}, "")
    settings.check_finite({"a": [1, 2.5, "x"], "b": {"c": None}}, "")
