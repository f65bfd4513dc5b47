"""Datasets (issue 15): every builder writes its ``kind``, every read checks it, and a Layer's
values are checked where they matter (finite, indices, unit normals, fn >= 0, Coulomb,
per-grain balance of a static layer within the static criterion)."""
import numpy as np
import pytest

from incline import cli, io
from incline.collect import collect, layer_outcomes
from incline.config import STATIC_FORCE_TOL
from incline.datasets import KINDS, DatasetError, check, read
from incline.datasets.layer import grain_imbalance
from incline.elastic.fit import fit_profiles, synthetic_profiles
from incline.micro import aggregate, analyse_layer
from incline.prepare.alpha_c import static_fraction
from incline.response import reduce_profiles, respond
from incline.response.synthetic import triangular_stack
from test_micro_builders import stacked_lattice


@pytest.fixture(scope="module")
def stack():
    """Frictionless triangular stack in exact equilibrium at alpha = 10 deg."""
    return triangular_stack(16, 8, alpha=10.0, seed=3, prep="GG")


def _one_line_error(capsys, rc, *words):
    err = capsys.readouterr().err
    assert rc == 2
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in err, (w, err)
    return err


def test_every_builder_writes_its_kind(stack, tmp_path):
    built = {"Layer": stack}
    built["Response"] = respond(stack, [0.0], 2, seed=1)
    built["Profiles"] = reduce_profiles([built["Response"]])
    built["Micro"] = analyse_layer(stack, band_bottom=1.0, band_top=1.0)
    built["MicroAggregate"] = aggregate([built["Micro"]])
    built["AlphaC"] = static_fraction([("GG", 20.0, 0, "static"), ("GG", 22.0, 0, "flowing")])
    built["Fit"] = fit_profiles(synthetic_profiles(tau=90.0, R=0.8, T=0.8, nu21=0.2,
                                                   t=np.linspace(-3, 3, 13), seed=1), map_size=5)
    layer_file = io.write_netcdf(stack, tmp_path / "layer.nc")
    built["Outcomes"] = layer_outcomes([layer_file])
    built["Summary"] = collect(built["Outcomes"])
    from incline.homogenise.direct import aggregate as direct_aggregate, layer_dataset
    from incline.modes.analysis import aggregate as modes_aggregate, analyse_layer as modes_of
    from incline.homogenise.lattice import rhombic_layer
    built["ElasticDirect"] = layer_dataset(rhombic_layer(36.0, 1, 0, m=8, thickness=14.0))
    built["ElasticDirectAggregate"] = direct_aggregate([built["ElasticDirect"]], n_boot=5)
    built["Modes"] = modes_of(stack)
    built["ModesAggregate"] = modes_aggregate([built["Modes"]])
    from incline.alpha_c_study.collect import scan_from_layers, study_dataset
    built["AlphaCStudy"] = study_dataset([scan_from_layers("v", stack.attrs["prep"],
                                                           [dict(stack.attrs)])])
    assert set(built) == set(KINDS)
    for kind, ds in built.items():
        assert ds.attrs["kind"] == kind
        path = io.write_netcdf(ds, tmp_path / f"{kind}.nc")
        assert read(path, kind).attrs["kind"] == kind          # the file says it and passes
        other = "Layer" if kind != "Layer" else "Profiles"
        with pytest.raises(DatasetError, match=f"expected a {other} dataset, got a {kind} dataset"):
            read(path, other)


def test_files_without_kind_are_recognised_by_their_variables(stack, tmp_path):
    old = stack.copy()
    del old.attrs["kind"]
    path = io.write_netcdf(old, tmp_path / "old.nc")
    assert read(path, "Layer").sizes["grain"] == stack.sizes["grain"]
    with pytest.raises(DatasetError, match="expected a Micro dataset, got a Layer dataset"):
        read(path, "Micro")
    junk = io.write_netcdf(old[["x", "y"]], tmp_path / "junk.nc")
    with pytest.raises(DatasetError, match="not a dataset of this study"):
        read(junk, "Layer")


def _corrupt(ds, name, k, value):
    out = ds.copy(deep=True)
    out[name].values[k] = value
    return out


@pytest.mark.parametrize("name,value,message", [
    ("fn", np.nan, "fn has 1 non-finite"),
    ("x", np.inf, "x has 1 non-finite"),
    ("fn", -0.5, "fn = -0.5 < 0"),
    ("nx", 0.9, "not a unit vector"),
    ("contact_j", 10 ** 6, "out of range"),
    ("radius", 0.0, "radius and mass must be > 0"),
])
def test_layer_values_are_checked(stack, name, value, message):
    with pytest.raises(DatasetError, match=message):
        check(_corrupt(stack, name, 3, value), "Layer")


def test_self_contact_and_coulomb_limit(stack):
    bad = stack.copy(deep=True)
    bad["contact_j"].values[0] = bad["contact_i"].values[0]
    with pytest.raises(DatasetError, match="joins a grain to itself"):
        check(bad, "Layer", balance=False)
    fn = float(stack.fn[5])
    over = _corrupt(stack, "ft", 5, 0.5 * fn * (1 + 2 * STATIC_FORCE_TOL))   # mu = 0.5
    with pytest.raises(DatasetError, match=r"\|ft\| > mu fn"):
        check(over, "Layer", balance=False)
    at = _corrupt(stack, "ft", 5, 0.5 * fn)                                  # on the cone: fine
    check(at, "Layer", balance=False)


def test_static_balance_within_the_static_criterion(stack):
    f, t = grain_imbalance(stack)
    mob = stack.fixed.values == 0
    assert f[mob].max() < 1e-12 and t[mob].max() < 1e-12          # the exact stack
    # a tilted square lattice with friction: ft carries the downhill weight, torques balance
    sq, _ = stacked_lattice("square", 6, 5, alpha=12.0, p=3.0)
    check(sq, "Layer")
    # one contact force off by twice the criterion (the grain's weight is 1)
    k = int(np.flatnonzero(stack.fixed.values[stack.contact_i.values] == 0)[0])
    off = _corrupt(stack, "fn", k, float(stack.fn[k]) + 2 * STATIC_FORCE_TOL)
    with pytest.raises(DatasetError, match="out of balance.*force / weight"):
        check(off, "Layer")
    off.attrs["prep_force_tol"] = 1e-2       # the layer's own, looser criterion
    check(off, "Layer")
    off.attrs["outcome"] = "flowing"         # a flowing layer is not held to balance
    off.attrs["prep_force_tol"] = STATIC_FORCE_TOL
    check(off, "Layer")
    spin = _corrupt(sq, "ft", 0, float(sq.ft[0]) + 2 * STATIC_FORCE_TOL)
    with pytest.raises(DatasetError, match="out of balance"):
        check(spin, "Layer")


@pytest.mark.parametrize("name,value,word", [("fn", -0.2, "fn"), ("nx", 0.5, "unit vector"),
                                             ("fn", "shift", "out of balance")])
def test_respond_refuses_inconsistent_layers(stack, tmp_path, capsys, name, value, word):
    k = 20
    value = float(stack.fn[k]) * 1.05 if value == "shift" else value
    path = io.write_netcdf(_corrupt(stack, name, k, value), tmp_path / "bad.nc")
    out = tmp_path / "r.nc"
    rc = cli.main(["respond", str(path), "--loads", "2", "--out", str(out)])
    _one_line_error(capsys, rc, str(path), word)
    assert not out.exists()


def test_micro_refuses_nan_forces(stack, tmp_path, capsys):
    bad = stack.copy(deep=True)
    bad["fn"].values[:] = np.nan
    bad["ft"].values[:] = np.nan
    path = io.write_netcdf(bad, tmp_path / "nan.nc")
    rc = cli.main(["micro", str(path), "--out", str(tmp_path / "m.nc")])
    _one_line_error(capsys, rc, "non-finite")
    assert not (tmp_path / "m.nc").exists()


def test_outcomes_alpha_c_collect_and_figures_refuse_wrong_kinds(stack, tmp_path, capsys):
    prof = io.write_netcdf(reduce_profiles([respond(stack, [0.0], 2, seed=1)]),
                           tmp_path / "profiles.nc")
    layer = io.write_netcdf(stack, tmp_path / "layer.nc")
    rc = cli.main(["outcomes", str(layer), str(prof), "--out", str(tmp_path / "o.nc")])
    _one_line_error(capsys, rc, "expected a Layer dataset, got a Profiles dataset")
    rc = cli.main(["alpha-c", str(prof), "--out", str(tmp_path / "a.nc")])
    _one_line_error(capsys, rc, "expected a Layer dataset, got a Profiles dataset")
    assert cli.main(["outcomes", str(layer), "--out", str(tmp_path / "o.nc")]) == 0
    capsys.readouterr()
    rc = cli.main(["collect", "--outcomes", str(tmp_path / "o.nc"), "--fits", str(prof),
                   "--out", str(tmp_path / "s.nc")])
    _one_line_error(capsys, rc, "expected a Fit dataset, got a Profiles dataset")
    rc = cli.main(["figures", str(layer), "--outdir", str(tmp_path / "fig")])
    _one_line_error(capsys, rc, "expected a Summary dataset, got a Layer dataset")
    rc = cli.main(["fit", str(layer), "--out", str(tmp_path / "f.nc")])
    _one_line_error(capsys, rc, "expected a Profiles dataset, got a Layer dataset")
    for p in ("o2.nc", "a.nc", "s.nc", "f.nc"):
        assert not (tmp_path / p).exists()
