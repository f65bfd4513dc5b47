"""Errors (issue 15): one line and exit status 2 for every expected error (missing,
unreadable, truncated, wrong-kind file; bad value; unwritable output), before any work;
a traceback only with --debug; a truncated checkpoint is discarded, not fatal."""
import logging

import numpy as np
import pytest

from incline import cli, io
from incline.datasets import DatasetError
from incline.prepare.checkpoint import Checkpoint
from incline.response.synthetic import triangular_stack


@pytest.fixture(scope="module")
def layer_file(tmp_path_factory):
    return io.write_netcdf(triangular_stack(12, 6), tmp_path_factory.mktemp("l") / "layer.nc")


def _one_line(capsys, rc, *words):
    err = capsys.readouterr().err
    assert rc == 2, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in err, (w, err)


def _truncated(src, dst, keep=0.5):
    data = src.read_bytes()
    dst.write_bytes(data[: int(len(data) * keep)])
    return dst


@pytest.mark.parametrize("cmd", [["respond"], ["micro"], ["fit"], ["profiles"],
                                 ["micro-aggregate"], ["outcomes"], ["alpha-c"], ["export"]])
def test_missing_unreadable_truncated_files_are_one_line(tmp_path, capsys, layer_file, cmd):
    extra = ["--xyz", str(tmp_path / "a.xyz")] if cmd == ["export"] else \
        ["--out", str(tmp_path / "out.nc")]
    garbage = tmp_path / "garbage.nc"
    garbage.write_bytes(b"this is not netCDF\n" * 50)
    cases = {"no such file": tmp_path / "missing.nc", "unreadable": garbage,
             "directory": tmp_path}
    if cmd != ["export"]:   # export has its own reader (a Layer or a DEM state file)
        cases["truncated"] = _truncated(layer_file, tmp_path / "cut.nc")
    for word, path in cases.items():
        rc = cli.main(cmd + [str(path)] + extra)
        _one_line(capsys, rc, str(path))
    assert not (tmp_path / "out.nc").exists()


def test_debug_shows_the_traceback(tmp_path):
    with pytest.raises(DatasetError, match="no such file"):
        cli.main(["--debug", "fit", str(tmp_path / "missing.nc"), "--out", str(tmp_path / "f.nc")])


def test_bad_values_are_refused_at_the_door(capsys, layer_file, tmp_path):
    out = str(tmp_path / "x.nc")
    prep = ["prepare", "--prep", "GG", "--alpha", "0", "--n-grains", "100", "--out", out]
    cases = [
        (prep + ["--seed", str(2 ** 63)], "--seed"),
        (prep + ["--seed", "-1"], "--seed"),
        (prep + ["--seed", "0", "--gg-max-drop-time", "0"], "--gg-max-drop-time"),
        (prep + ["--seed", "0", "--gg-max-drop-time", "0.1"], "gg_max_drop_time"),
        (prep + ["--seed", "0", "--mu", "nan"], "--mu"),
        (prep + ["--seed", "0", "--mu", "11"], "--mu"),
        (["prepare", "--prep", "GG", "--alpha", "nan", "--n-grains", "100", "--seed", "0",
          "--out", out], "--alpha"),
        (["respond", str(layer_file), "--theta", "nan", "--out", out], "--theta"),
        (["respond", str(layer_file), "--w", "0", "--out", out], "--w"),
        (["respond", str(layer_file), "--F0", "0", "--out", out], "--F0"),
        (["respond", str(layer_file), "--load-depth", "3", "1", "--out", out], "--load-depth"),
        (["respond", str(layer_file), "--baseline", "static", "--out", out], "--baseline"),
        (["respond", str(layer_file), "--slip-iterations", "2", "--method", "incremental",
          "--out", out], "--slip-iterations"),
        (["micro", str(layer_file), "--epsilon", "nan", "--out", out], "--epsilon"),
        (["micro", str(layer_file), "--order", "3", "--out", out], "--order"),
        (["respond-batch", str(layer_file), "--batch-size", "0", "--out", out], "--batch-size"),
        (["export", str(layer_file), "--xyz", out, "--steps", "10"], "--lammps"),
    ]
    for argv, word in cases:
        rc = cli.main(argv)
        _one_line(capsys, rc, word)
    assert not (tmp_path / "x.nc").exists()


def test_outputs_are_checked_before_any_work(tmp_path, capsys, monkeypatch, layer_file):
    import incline.prepare.api as api
    import incline.response.api as rapi

    def no_work(*a, **k):
        raise AssertionError("the work started before the output was checked")
    monkeypatch.setattr(api, "prepare_to_file", no_work)
    monkeypatch.setattr(rapi, "respond", no_work)
    a_file = tmp_path / "file"
    a_file.write_text("x")
    for out in (tmp_path, a_file / "sub" / "x.nc"):
        rc = cli.main(["prepare", "--prep", "RL", "--alpha", "0", "--n-grains", "100",
                       "--seed", "0", "--out", str(out)])
        _one_line(capsys, rc, "--out", str(out))
        rc = cli.main(["respond", str(layer_file), "--out", str(out)])
        _one_line(capsys, rc, "--out")
    rc = cli.main(["figures", str(layer_file), "--outdir", str(a_file)])
    _one_line(capsys, rc, "--outdir")


def test_truncated_checkpoint_is_discarded_with_one_log_line(tmp_path, caplog, layer_file):
    ck = _truncated(layer_file, tmp_path / "layer.nc.ckpt.nc")
    c = Checkpoint(ck, {"a": 1})
    with caplog.at_level(logging.WARNING, logger="incline.prepare"):
        assert c.load_sim("rain") is None
    assert not ck.exists()
    lines = [r.getMessage() for r in caplog.records if "checkpoint" in r.getMessage()]
    assert len(lines) == 1 and "unreadable" in lines[0] and "afresh" in lines[0]
    assert c.load_arrays("drops") is None      # nothing left: a fresh start


def test_rerun_after_a_truncated_checkpoint_gives_the_uninterrupted_layer(tmp_path, monkeypatch,
                                                                          layer_file):
    from incline.prepare.api import prepare_to_file
    from incline.prepare.settings import PrepareConfig
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "0")
    cfg = PrepareConfig(prep="RL", alpha=0.0, n_grains=100, seed=4, aspect=0.25, max_time=150.0)
    ref = io.read_netcdf(prepare_to_file(cfg, tmp_path / "ref.nc"))
    out = tmp_path / "layer.nc"
    _truncated(layer_file, tmp_path / "layer.nc.ckpt.nc")
    new = io.read_netcdf(prepare_to_file(cfg, out))
    assert not (tmp_path / "layer.nc.ckpt.nc").exists()
    for v in ("x", "y", "fn", "ft"):
        np.testing.assert_array_equal(new[v].values, ref[v].values)
