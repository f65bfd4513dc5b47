"""Aggregation over seeds (flowing layers counted, not averaged) and the command line."""
import numpy as np
import pytest

from incline import cli, io
from incline.micro import aggregate, analyse_layer, flowing_placeholder
from incline.response.synthetic import triangular_stack
from test_micro_builders import jittered_layer, layer

PARAMS = dict(band_bottom=1.5, band_top=1.5)


def _static(seed):
    ds = jittered_layer(16, 10, seed=seed)
    ds.attrs["prep"] = "AV"
    return ds


def _flowing(seed):
    ds = _static(seed)
    ds.attrs["outcome"] = "flowing"
    return ds


def test_aggregate_counts_flowing_and_averages_static():
    statics = [analyse_layer(_static(s), **PARAMS) for s in (1, 2, 3)]
    flows = [flowing_placeholder(_flowing(s), **PARAMS) for s in (4, 5)]
    agg = aggregate(statics + flows)
    assert int(agg.n_layers) == 5 and int(agg.n_static) == 3 and int(agg.n_flowing) == 2
    assert agg.attrs["seeds"] == [1, 2, 3] and agg.attrs["seeds_flowing"] == [4, 5]
    assert str(agg.prep.values) == "AV" and float(agg.alpha) == 12.0
    for v in ("Z", "Z_star", "phi", "S", "mobilisation_mean", "frac_own_weight", "n_s"):
        vals = np.array([float(m[v]) for m in statics])
        assert float(agg[v]) == pytest.approx(vals.mean()), v
        assert float(agg[f"{v}_std"]) == pytest.approx(vals.std(ddof=1)), v
        assert int(agg[f"{v}_count"]) == 3
        assert agg[v].attrs["ancillary_variables"] == f"{v}_std {v}_count"
    prof = np.stack([m.phi_profile.values for m in statics])
    np.testing.assert_allclose(agg.phi_profile.values, prof.mean(axis=0))
    np.testing.assert_allclose(agg.mobilisation_pdf.values,
                               np.mean([m.mobilisation_pdf.values for m in statics], axis=0))
    # the curve of the mean coefficients is the mean of the curves
    np.testing.assert_allclose(agg.P_psi_fit.values,
                               np.mean([m.P_psi_fit.values for m in statics], axis=0))
    assert "sliding_t" not in agg
    assert np.all(agg.psi_lobe_count.values[np.isfinite(agg.psi_lobe.values)] == 3)


def test_aggregate_of_flowing_layers_only_and_of_raw_layer_files():
    agg = aggregate([flowing_placeholder(_flowing(s), **PARAMS) for s in (1, 2)])
    assert int(agg.n_flowing) == 2 and int(agg.n_static) == 0
    assert np.isnan(float(agg.Z)) and int(agg.Z_count) == 0
    # a Layer file of a flowing layer is counted too
    agg2 = aggregate([analyse_layer(_static(1), **PARAMS), _flowing(2)])
    assert int(agg2.n_flowing) == 1 and int(agg2.n_static) == 1
    assert np.isnan(float(agg2.Z_std))                     # one layer: no spread


def test_aggregate_refuses_mixed_inputs():
    a = analyse_layer(_static(1), **PARAMS)
    b = _static(2); b.attrs["alpha"] = 14.0
    with pytest.raises(ValueError, match="alpha"):
        aggregate([a, analyse_layer(b, **PARAMS)])
    with pytest.raises(ValueError, match="band_top"):
        aggregate([a, analyse_layer(_static(2), band_bottom=1.5, band_top=2.0)])
    with pytest.raises(ValueError, match="Micro dataset"):
        aggregate([a, _static(3)])


def test_placeholder_refuses_static_layer():
    with pytest.raises(ValueError, match="not static"):
        flowing_placeholder(_static(1))


def _balanced(seed):
    """A static layer in exact equilibrium (``incline micro`` refuses unbalanced ones)."""
    return triangular_stack(16, 10, alpha=12.0, seed=seed, prep="AV")


def test_command_line(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "0")
    paths = []
    for s in (1, 2):
        p = tmp_path / f"layer{s}.nc"
        io.write_netcdf(_balanced(s), p)
        paths.append(p)
    pf = tmp_path / "layer3.nc"
    io.write_netcdf(_flowing(3), pf)
    outs = []
    for i, p in enumerate(paths):
        out = tmp_path / f"micro{i}.nc"
        assert cli.main(["micro", str(p), "--out", str(out), "--bands", "1.5", "1.5",
                         "--epsilon", "0.02", "--psi-bins", "18"]) == 0
        outs.append(out)
    m = io.read_netcdf(outs[0])
    direct = analyse_layer(io.read_netcdf(paths[0]), epsilon=0.02, psi_bins=18, **PARAMS)
    for v in ("Z", "Z_star", "S", "phi", "n_s", "mobilisation_mean", "frac_own_weight"):
        assert float(m[v]) == pytest.approx(float(direct[v]))
    np.testing.assert_allclose(m.sliding_n.values, direct.sliding_n.values)
    assert m.sizes["psi"] == 18 and m.attrs["seed"] == 1 and "git_commit" in m.attrs
    # a flowing layer is refused with one clear line (exit 2), or written as a placeholder
    assert cli.main(["micro", str(pf), "--out", str(tmp_path / "x.nc")]) == 2
    assert "flowing" in capsys.readouterr().err
    assert not (tmp_path / "x.nc").exists()
    fo = tmp_path / "micro_flow.nc"
    assert cli.main(["micro", str(pf), "--out", str(fo), "--allow-flowing", "--bands", "1.5",
                     "1.5", "--epsilon", "0.02", "--psi-bins", "18"]) == 0
    agg = tmp_path / "agg.nc"
    assert cli.main(["micro-aggregate", *map(str, outs), str(fo), "--out", str(agg)]) == 0
    a = io.read_netcdf(agg)
    assert int(a.n_static) == 2 and int(a.n_flowing) == 1
    assert float(a.Z) == pytest.approx(np.mean([float(io.read_netcdf(o).Z) for o in outs]))
    # no flowing layer at all
    assert cli.main(["micro-aggregate", *map(str, outs), "--out", str(agg)]) == 0
    assert int(io.read_netcdf(agg).n_flowing) == 0


def test_empty_bulk_gives_nan_not_an_error():
    # a single row of grains on the substrate: the default bands leave no bulk
    x = np.arange(4) + 0.5
    ds = layer(np.r_[x, x], np.r_[np.zeros(4), np.ones(4)], np.full(8, 0.5),
               [1] * 4 + [0] * 4, np.arange(4), np.arange(4) + 4, np.ones(4), np.zeros(4), L=4.0)
    m = analyse_layer(ds)
    assert int(m.n_bulk) == 0 and np.isnan(float(m.Z)) and np.isnan(float(m.phi))
    assert float(m.S) == pytest.approx(2 * 4 / (3 * 4))


def test_profile_bins_empty_in_some_layers():
    # thin depth bins (h / 40 ~ 0.2 <d>) are empty of grain centres in some layers: the
    # mean is over the layers where the bin holds grains, and the count says how many
    statics = [analyse_layer(_static(s), profile_bins=40, **PARAMS) for s in (1, 2, 3)]
    agg = aggregate(statics)
    zp = np.stack([m.Z_profile.values for m in statics])
    finite = np.isfinite(zp).sum(axis=0)
    assert np.any(finite < 3)
    np.testing.assert_array_equal(agg.Z_profile_count.values, finite)
    with np.errstate(invalid="ignore"):
        expected = np.nansum(zp, axis=0) / finite
    np.testing.assert_allclose(agg.Z_profile.values, expected)
