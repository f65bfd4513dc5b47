"""The direct-tensor datasets (incline.homogenise.direct) and their way into the summary:
per-layer tensors of lattice layers of known axis, the aggregate's bootstrap over layers,
a flowing layer left out, and collect's tau_direct ... on (prep, alpha)."""
import numpy as np
import pytest

from incline.collect import collect, layer_outcomes
from incline.homogenise.direct import aggregate, layer_dataset
from incline.homogenise.lattice import rhombic_layer
from incline.io import read_netcdf, write_netcdf


def test_direct_datasets_to_summary(tmp_path):
    paths, direct = [], []
    for seed in (0, 1, 2):
        ds = rhombic_layer(36.0, 3, -1, m=10, thickness=14.0, dilution=0.15, seed=seed,
                           prep="GG")
        if seed == 2:
            ds.attrs["outcome"] = "flowing"
        p = tmp_path / f"layer{seed}.nc"
        write_netcdf(ds, p)
        paths.append(p)
        d = layer_dataset(ds)
        q = tmp_path / f"direct{seed}.nc"
        write_netcdf(d, q)
        direct.append(q)
    gamma = float(ds.attrs["lattice_gamma"])
    flowing = read_netcdf(direct[2])
    assert np.isnan(float(flowing["tau"])) and flowing.attrs["outcome"] == "flowing"
    for q in direct[:2]:
        d = read_netcdf(q)
        assert abs((float(d["tau"]) - gamma + 90) % 180 - 90) < 6.0   # 15 % dilution
        assert d["C"].dims == ("voigt_i", "voigt_j")
    agg = aggregate([read_netcdf(q) for q in direct], n_boot=50, seed=0)
    assert agg.attrs["n_layers"] == 2 and agg.attrs["n_files"] == 3
    assert np.isfinite(float(agg["tau_stderr"])) and float(agg["tau_stderr"]) > 0
    again = aggregate([read_netcdf(q) for q in direct], n_boot=50, seed=0)
    assert float(again["tau_stderr"]) == float(agg["tau_stderr"])
    ap = tmp_path / "agg.nc"
    write_netcdf(agg, ap)
    summary = collect(layer_outcomes(paths), fits=[ap])
    sel = dict(prep="GG", alpha=0.0)
    for k in ("tau", "G_over_E1", "E2_over_E1", "nu21"):
        assert float(summary[f"{k}_direct"].sel(**sel)) == pytest.approx(float(agg[k]))
        assert f"{k}_direct_stderr" in summary
    assert int(summary["n_layers_direct"].sel(**sel)) == 2
    assert "tau" not in summary            # a direct aggregate is not taken for a fit
