import numpy as np
import xarray as xr

from incline import io
from incline.layer import make_layer_dataset, surface_and_base, validate_layer
import pytest


def test_write_netcdf_roundtrip_and_provenance(tmp_path, monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "0")
    ds = xr.Dataset({"a": ("x", np.arange(3.0), io.attrs("force", "a force"))})
    p = io.write_netcdf(ds, tmp_path / "a.nc", config={"k": 1}, prep="GG", alpha=10.0)
    back = io.read_netcdf(p)
    np.testing.assert_array_equal(back["a"].values, [0.0, 1.0, 2.0])
    for key in ("incline_version", "git_commit", "config_sha256", "created", "prep", "alpha"):
        assert key in back.attrs
    assert back.attrs["created"] == "1970-01-01T00:00:00Z"
    assert back["a"].attrs["units"] == "1" and back["a"].attrs["reduced_units"] == "<m> g"
    assert back.attrs["config_sha256"] == io.config_sha256({"k": 1})
    assert not list(tmp_path.glob(".*tmp*"))


def test_surface_and_base_of_a_flat_stack():
    # substrate row of radius-0.5 grains centred at y=0; mobile rows at y=1, 2
    L = 10.0
    xs = np.arange(10) + 0.5
    x = np.concatenate([xs, xs, xs]); y = np.concatenate([np.zeros(10), np.ones(10), 2 * np.ones(10)])
    r = np.full(30, 0.5); fixed = np.r_[np.ones(10), np.zeros(20)]
    ys, yb = surface_and_base(x, y, r, fixed, L)
    assert yb == pytest.approx(0.5) and ys == pytest.approx(2.5)


def test_validate_layer_refuses_flowing():
    e = np.zeros(0)
    ds = make_layer_dataset([0.5], [1.0], [0.5], [1.0], [0], e, e, e, e, e, e, alpha=25, mu=0.5,
                            kn=1000, kt=500, L=1.0, dt=1e-3, seed=0, prep="RL", outcome="flowing")
    with pytest.raises(ValueError, match="flowing"):
        validate_layer(ds, require_static=True)
