"""`incline modes`, `incline modes-aggregate`, `incline collect --modes` and figure 7: the
files hold what the analysis computes, bad input stops with one error before any eigensolve,
and figure 7 plots the summary's values."""
import numpy as np
import pytest

from incline.cli import main
from incline.io import read_netcdf, write_netcdf
from incline.prepare import PrepareConfig, prepare_layer


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("modes")
    paths = []
    for seed in (1, 2):
        lay = prepare_layer(PrepareConfig(prep="RL", alpha=5.0, n_grains=150, seed=seed))
        paths.append(write_netcdf(lay, d / f"layer{seed}.nc", prep="RL", alpha=5.0, seed=seed))
    return d, paths


def test_modes_command_and_aggregate(files, capsys):
    d, layers = files
    outs = []
    for k, lay in enumerate(layers):
        out = d / f"modes{k}.nc"
        assert main(["modes", str(lay), "--out", str(out)]) == 0
        outs.append(out)
    ds = read_netcdf(outs[0])
    assert list(ds["contact_rule"].values) == ["sticking", "sliding"]
    w = ds["omega_sq"].values
    assert w.shape == (2, ds.attrs["n_dof"]) and (np.diff(w, axis=1) >= 0).all()
    assert ds.attrs["prep"] == "RL" and float(ds.attrs["alpha"]) == 5.0
    assert "omega*" in capsys.readouterr().out
    # the lowest-k solver gives the same lowest eigenvalues
    low = d / "low.nc"
    assert main(["modes", str(layers[0]), "--method", "lowest", "--k", "25", "--out", str(low)]) == 0
    np.testing.assert_allclose(read_netcdf(low)["omega_sq"].values, w[:, :25], rtol=1e-8,
                               atol=1e-8 * w.max())
    agg = d / "agg.nc"
    assert main(["modes-aggregate", *map(str, outs), "--out", str(agg)]) == 0
    a = read_netcdf(agg)
    per = [read_netcdf(p) for p in outs]
    np.testing.assert_allclose(a["omega_star"].values,
                               np.mean([p["omega_star"].values for p in per], axis=0))
    np.testing.assert_allclose(a["dos"].values, np.mean([p["dos"].values for p in per], axis=0))
    assert a.attrs["n_layers"] == 2 and (a["n_zero_count"].values == 2).all()


def test_collect_with_modes_and_figure7(files, tmp_path):
    d, layers = files
    mods = [tmp_path / f"m{k}.nc" for k in range(2)]
    for lay, m in zip(layers, mods):
        assert main(["modes", str(lay), "--out", str(m)]) == 0
    agg = tmp_path / "agg.nc"
    assert main(["modes-aggregate", *map(str, mods), "--out", str(agg)]) == 0
    outc = tmp_path / "outcomes.nc"
    assert main(["outcomes", *map(str, layers), "--out", str(outc)]) == 0
    summ = tmp_path / "summary.nc"
    assert main(["collect", "--outcomes", str(outc), "--preps", "RL", "--modes", str(agg),
                 "--out", str(summ)]) == 0
    s = read_netcdf(summ)
    a = read_netcdf(agg)
    np.testing.assert_array_equal(s["modes_omega_star"].sel(prep="RL", alpha=5.0).values,
                                  a["omega_star"].values)
    np.testing.assert_array_equal(s["modes_dos"].sel(prep="RL", alpha=5.0).values, a["dos"].values)
    assert int(s["modes_n_layers"].sel(prep="RL", alpha=5.0)) == 2

    from incline.figures.modes import draw_fig7
    fig, axes = draw_fig7(s)
    lines = {ln.get_gid(): ln for ax in axes.ravel() for ln in ax.get_lines() if ln.get_gid()}
    for rule in ("sticking", "sliding"):
        y = lines[f"dos:RL:5:{rule}"].get_ydata()
        ref = s["modes_dos"].sel(prep="RL", alpha=5.0, contact_rule=rule).values
        np.testing.assert_array_equal(y, ref[: y.size])
        for name in ("omega_star", "soft_fraction", "n_zero"):
            ln = lines[f"{name}:RL:{rule}"]
            np.testing.assert_array_equal(
                ln.get_ydata(), s[f"modes_{name}"].sel(prep="RL", contact_rule=rule).values[
                    s["modes_n_layers"].sel(prep="RL").values > 0])
    # no alpha_c in this summary: plotted against alpha itself
    np.testing.assert_array_equal(lines["omega_star:RL:sticking"].get_xdata(), [5.0])
    from incline.figures import make_figures
    paths = make_figures(s, tmp_path / "fig", dpi=40, only=["fig7_modes"])
    assert [p.name for p in paths] == ["fig7_modes.png", "fig7_modes.pdf"]


def _spy(monkeypatch):
    import incline.modes.analysis as an
    calls = []
    monkeypatch.setattr(an, "spectrum", lambda *a, **k: calls.append(1) or (_ for _ in ()).throw(
        AssertionError("eigensolve reached")))
    return calls


@pytest.mark.parametrize("change, message", [
    (lambda ds: ds.assign_attrs(outcome="flowing"), "not 'static'"),
    # refused by the Layer contract when the file is read (incline.datasets.layer)
    (lambda ds: ds.isel(contact=slice(0, 0)), "static layer out of balance"),
    (lambda ds: ds.assign(fn=ds["fn"].where(ds["contact"] != 3)), "fn has 1 non-finite"),
    (lambda ds: ds.assign(x=ds["x"].where(ds["grain"] != 7)), "x has 1 non-finite"),
    (lambda ds: ds.assign(mass=ds["mass"] * 0), "radius and mass must be > 0"),
])
def test_bad_input_one_error_before_any_eigensolve(files, tmp_path, monkeypatch, capsys,
                                                   change, message):
    _, layers = files
    bad = tmp_path / "bad.nc"
    write_netcdf(change(read_netcdf(layers[0])), bad)
    calls = _spy(monkeypatch)
    assert main(["modes", str(bad), "--out", str(tmp_path / "m.nc")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("error:") == 1, err
    assert not calls and not (tmp_path / "m.nc").exists()


def test_bad_options(files, tmp_path, capsys):
    _, layers = files
    assert main(["modes", str(layers[0]), "--method", "lowest", "--k", "0",
                 "--out", str(tmp_path / "m.nc")]) == 2
    assert "k = 0" in capsys.readouterr().err
    assert main(["modes", str(layers[0]), "--epsilon", "1.5", "--out", str(tmp_path / "m.nc")]) == 2
    assert "epsilon" in capsys.readouterr().err


def test_same_layer_same_numbers_bit_for_bit(files, tmp_path):
    _, layers = files
    for method in ("full", "lowest"):
        a, b = tmp_path / f"a_{method}.nc", tmp_path / f"b_{method}.nc"
        for out in (a, b):
            assert main(["modes", str(layers[1]), "--method", method, "--k", "20",
                         "--out", str(out)]) == 0
        da, db = read_netcdf(a), read_netcdf(b)
        for name in ("omega_sq", "participation", "rotational_fraction", "dos", "map_ux"):
            np.testing.assert_array_equal(da[name].values, db[name].values)
