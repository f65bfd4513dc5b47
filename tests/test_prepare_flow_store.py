"""The AV flow store (incline.prepare.flow_store): AV layers of one seed at several angles
share one flow stage, and each is bit for bit the layer computed without the store."""
import dataclasses

import numpy as np
import pytest

from incline.cli import main
from incline.dem.state import state_dataset
from incline.io import read_netcdf
from incline.prepare import PrepareConfig, prepare_to_file
from incline.prepare import flow_store as fs
from incline.prepare.api import config_dict
from incline.prepare.avalanche import av_flow

N = 120
GRAIN = ("x", "y", "vx", "vy", "w", "img")
LAYER = ("x", "y", "vx", "vy", "w", "fn", "ft", "contact_i", "contact_j",
         "flow_t", "flow_ke", "flow_vx", "flow_t0")
#: attributes that are wall-clock readings, the file's making or the store's provenance
CLOCKS = {"wall_time", "created", "info_flow_called_wall", "git_commit", "info_flow_from_store"}


def _same_layers(a, b):
    for v in LAYER:
        np.testing.assert_array_equal(a[v].values, b[v].values, err_msg=v)
    for k in set(a.attrs) | set(b.attrs):
        if k not in CLOCKS:
            assert str(a.attrs.get(k)) == str(b.attrs.get(k)), k


def test_layers_sharing_the_flow_stage_are_those_computed_alone(tmp_path, monkeypatch):
    import incline.prepare.avalanche as av
    flows = []
    monkeypatch.setattr(av, "av_flow", lambda cfg, rng: flows.append(cfg.alpha) or av_flow(cfg, rng))
    store = tmp_path / "store"
    for i, alpha in enumerate((4.0, 12.0)):
        cfg = PrepareConfig(prep="AV", alpha=alpha, n_grains=N, seed=3)
        alone = read_netcdf(prepare_to_file(cfg, tmp_path / f"alone{i}.nc"))
        shared = read_netcdf(prepare_to_file(cfg, tmp_path / f"shared{i}.nc", av_flow_store=store))
        _same_layers(alone, shared)
        # one stage in the store, made by the first shared layer, read by the second
        assert len(list(store.glob("av_flow_*.nc"))) == 1
    assert flows == [4.0, 4.0, 12.0]   # alone, shared (computed), alone; shared (read)
    assert shared.attrs["info_flow_from_store"] == 1.0 and "info_flow_from_store" not in alone.attrs
    assert alone.attrs["prep_alpha"] == 12.0
    assert not list(tmp_path.glob("*.ckpt.nc"))


def test_the_cli_option_reaches_the_store_and_other_protocols_ignore_it(tmp_path):
    store = tmp_path / "store"
    for prep in ("AV", "RL"):
        rc = main(["prepare", "--prep", prep, "--alpha", "6", "--n-grains", str(N), "--seed", "1",
                   "--av-flow-store", str(store), "--out", str(tmp_path / f"{prep}.nc")])
        assert rc == 0
    assert len(list(store.glob("av_flow_*.nc"))) == 1   # RL wrote nothing there


def _flowed(cfg):
    sim, info, x0 = av_flow(cfg, np.random.default_rng(cfg.seed))
    return state_dataset(sim), info, x0


@pytest.mark.parametrize("field,value", [("alpha", 11.0), ("max_time", 300.0),
                                         ("flow_detect", "on"), ("av_arrest", "until_static"),
                                         ("av_quench_gamma", 5.0), ("av_quench_time", 3.0)])
def test_the_flow_stage_does_not_read_the_fields_left_out_of_the_key(field, value):
    """Each field of NOT_READ_BY_FLOW changed alone: the same flowed state, the same key."""
    assert field in fs.NOT_READ_BY_FLOW
    base = PrepareConfig(prep="AV", alpha=5.0, n_grains=N, seed=2)
    other = dataclasses.replace(base, **{field: value})
    assert getattr(other, field) != getattr(base, field)
    (a, ia, xa), (b, ib, xb) = _flowed(base), _flowed(other)
    for v in GRAIN + ("spring_i", "spring_j"):
        np.testing.assert_array_equal(a[v].values, b[v].values, err_msg=v)
    np.testing.assert_array_equal(xa, xb)
    assert ia == ib
    assert fs.FlowStore("d", config_dict(base)).path == fs.FlowStore("d", config_dict(other)).path


def test_the_key_follows_the_seed_the_flow_settings_and_the_code(monkeypatch):
    base = PrepareConfig(prep="AV", alpha=5.0, n_grains=N, seed=2)
    path = fs.FlowStore("d", config_dict(base)).path
    for change in ({"seed": 3}, {"av_flow_alpha": 19.0}, {"n_grains": N + 1}, {"mu": 0.4}):
        assert fs.FlowStore("d", config_dict(dataclasses.replace(base, **change))).path != path
    monkeypatch.setattr(fs, "source_hash", lambda *m: "other code")
    assert fs.FlowStore("d", config_dict(base)).path != path
