"""Every option of every subcommand is used or refused (issue 15).

For each subcommand and each of its options, :data:`CASES` gives a non-default value; the
command runs with and without it (in-process, on a small real layer), and the outputs (or
the error) must differ. A new option without a case fails :func:`test_every_option_has_a_case`.
``incline prepare``'s own options (one per PrepareConfig field) are too costly to run one by
one: each must reach its PrepareConfig field and be read by the preparation code
(:func:`test_prepare_options_reach_the_config_and_the_code`).
"""
import argparse
import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest

from incline import cli, io
from incline.elastic.fit import synthetic_profiles
from incline.parameters import PARAMETERS
from incline.figures.synthetic import synthetic_summary
from incline.prepare.api import prepare_to_file
from incline.prepare.settings import PrepareConfig
from test_resources import synthetic  # noqa: F401  (a fixture: benchmark folders)

PROVENANCE = {"created", "git_commit", "incline_version", "config_sha256"}
SRC = Path(__file__).resolve().parents[1] / "src" / "incline"

# cmd -> [(option dest, extra argv, argv of the run it is compared with or None: the base)]
RESPOND = [
    ("theta", ["--theta", "30"], None),
    ("loads", ["--loads", "3"], None),
    ("load_depth", ["--load-depth", "0", "1"], None),
    ("surface_tol", ["--surface-tol", "0.5"], None),
    ("method", ["--method", "incremental"], None),
    ("seed", ["--seed", "5"], None),
    ("w", ["--w", "3"], None),
    ("F0", ["--method", "incremental", "--F0", "3"], ["--method", "incremental"]),
    ("strip", ["--strip", "2"], None),
    ("store_forces", ["--store-forces"], None),
    ("store_forces", ["--store-forces", "--method", "incremental"], ["--method", "incremental"]),
    ("slip_iterations", ["--slip-iterations", "3", "--F0", "20"], ["--F0", "20"]),
    ("slip_iterations", ["--slip-iterations", "3", "--method", "dynamic"], ["--method", "dynamic"]),
    ("baseline", ["--method", "dynamic", "--baseline", "static"], ["--method", "dynamic"]),
    ("baseline", ["--baseline", "static"], None),
    ("ramp_time", ["--method", "dynamic", "--ramp-time", "2"], ["--method", "dynamic"]),
    ("ramp_time", ["--ramp-time", "2"], None),
]
LMP, XYZ = ["--lammps", "{D}/lmp"], ["--xyz", "{D}/l.xyz"]
CASES = {
    "respond": RESPOND,
    "respond-batch": RESPOND + [("batch", ["--batch", "1"], None),
                                ("batch_size", ["--batch-size", "1"], None)],
    "micro": [("bands", ["--bands", "0.5", "1"], None), ("epsilon", ["--epsilon", "0.2"], None),
              ("profile_bins", ["--profile-bins", "5"], None),
              ("mobilisation_bins", ["--mobilisation-bins", "5"], None),
              ("psi_bins", ["--psi-bins", "12"], None), ("order", ["--order", "2"], None),
              ("own_weight_tol", ["--own-weight-tol", "0.5"], None),
              ("allow_flowing", ["{flowing}", "--allow-flowing"], ["{flowing}"])],
    "fit": [("map_size", ["--map-size", "7"], None), ("n_boot", ["--n-boot", "4"], None),
            ("boot_seed", ["--boot-seed", "4"], None),
            ],
    "elastic-direct": [("window", ["--window", "0.1", "0.9"], None),
                       ("margin", ["--margin", "0.6"], None)],
    "elastic-direct-aggregate": [("n_boot", ["--n-boot", "4"], None),
                                 ("boot_seed", ["--boot-seed", "4"], None)],
    "modes": [("spectrum", ["--method", "lowest", "--k", "20"], ["--k", "20"]),
              ("k", ["--method", "lowest", "--k", "21"], ["--method", "lowest", "--k", "20"]),
              ("epsilon", ["--epsilon", "0.5"], None), ("n_maps", ["--n-maps", "2"], None)],
    "collect": [("scale", ["--scale", "other"], None), ("preps", ["--preps", "GG"], None),
                ("outcomes", ["--outcomes", "{profiles}"], None),
                ("profiles", ["--profiles", "{profiles}"], None),
                ("fits", ["--fits", "{fit}"], None),
                ("micro", ["--micro", "{micro_agg}"], None),
                ("alpha_c", ["--alpha-c", "{alpha_c}"], None),
                ("modes", ["--modes", "{modes_agg}"], None),
                ("snapshot", ["--snapshot", "{layer}", "{micro}"], None),
                ("sliding", ["--sliding", "{layer}", "{micro}"], None)],
    "figures": [("dpi", ["--dpi", "60"], None), ("only", ["--only", "fig4_moduli"], None)],
    "export": [("pair", LMP + ["--pair", "granular"], LMP), ("steps", LMP + ["--steps", "10"], LMP),
               ("xyz", LMP + XYZ, LMP), ("lammps", XYZ + LMP, XYZ),
               ("pair", XYZ + ["--pair", "granular"], XYZ),
               ("steps", XYZ + ["--steps", "10"], XYZ)],
    "resources": [("note", ["--note", "made on a laptop"], None)],
}
# the base run of each command ({name}: files of the `files` fixture, {D}: the run's folder)
BASE = {
    "respond": ["{layer}", "--loads", "2", "--theta", "0", "--out", "{D}/o.nc"],
    "respond-batch": ["{layer}", "--loads", "2", "--theta", "0", "--batch-size", "10",
                      "--out", "{D}/o.nc"],
    "micro": ["{layer}", "--bands", "1", "1", "--out", "{D}/o.nc"],
    "fit": ["{synthetic_profiles}", "--map-size", "5", "--n-boot", "3", "--out", "{D}/o.nc"],
    "elastic-direct": ["{layer}", "--window", "0.05", "0.95", "--margin", "0.5",
                       "--out", "{D}/o.nc"],
    "elastic-direct-aggregate": ["{direct}", "{direct}", "--n-boot", "3", "--out", "{D}/o.nc"],
    "modes": ["{layer}", "--out", "{D}/o.nc"],
    "collect": ["--outcomes", "{outcomes}", "--out", "{D}/o.nc"],
    "figures": ["{summary}", "--only", "fig2_profiles", "--outdir", "{D}/fig"],
    "export": ["{layer}"],
    "resources": ["{bench}", "--out", "{D}/r.yaml"],
}
OUTPUTS = {"out", "outdir"}   # where the output goes: every run reads its output there
# options whose effect needs more than this module's one-layer files; tested elsewhere
EXEMPT = {"fit": {"boot_levels"},   # tests/test_elastic_bootstrap.py: resampling loads too
          # the adaptive scan's round and state: tests/test_workflow_scan.py (every option of
          # the round functions, and a real scan through Snakemake)
          "alpha-c": {"state"},
          "alpha-c-round": {"previous", "prep", "round", "resolution", "grid", "max_alpha",
                            "max_rounds"},
          # the alpha_c study's collect and figure: tests/test_alpha_c_study.py runs each
          # option against the base run (test_collect_command_options_change_the_output,
          # test_collect_command_refuses_on_one_line, test_figure_command; --replace:
          # test_collect_command_replace_takes_the_later_scan, which needs two studies)
          "alpha-c-study": {"scan", "scans", "reference", "phi_angles", "resolution", "replace"},
          "alpha-c-study-figure": {"name", "dpi"},
          # the AV flow store changes no result by design (the same layer, cheaper):
          # tests/test_prepare_flow_store.py runs layers with and without it
          "prepare": {"av_flow_store"}}



@pytest.fixture(scope="module")
def files(tmp_path_factory, synthetic):  # noqa: F811
    d = tmp_path_factory.mktemp("files")
    f = {"bench": str(synthetic)}
    cfg = PrepareConfig(prep="RL", alpha=10.0, n_grains=100, seed=0, aspect=0.25, max_time=150.0)
    f["layer"] = str(prepare_to_file(cfg, d / "layer.nc"))
    lay = io.read_netcdf(f["layer"])
    assert lay.attrs["outcome"] == "static"
    lay.attrs["outcome"] = "flowing"
    f["flowing"] = str(io.write_netcdf(lay, d / "flowing.nc"))

    def run(*argv):
        assert cli.main(list(argv)) == 0, argv
    run("respond", f["layer"], "--loads", "2", "--theta", "0", "--out", str(d / "r.nc"))
    run("profiles", str(d / "r.nc"), "--out", str(d / "p.nc"))
    f["profiles"] = str(d / "p.nc")
    sp = synthetic_profiles(tau=90.0, R=0.8, T=0.8, nu21=0.2, t=np.linspace(-3, 3, 13), seed=1)
    f["synthetic_profiles"] = str(io.write_netcdf(sp, d / "sp.nc", prep="RL", alpha=10.0))
    run("fit", f["synthetic_profiles"], "--map-size", "5", "--n-boot", "3",
        "--out", str(d / "fit.nc"))
    f["fit"] = str(d / "fit.nc")
    run("micro", f["layer"], "--bands", "1", "1", "--out", str(d / "m.nc"))
    f["micro"] = str(d / "m.nc")
    run("micro-aggregate", f["micro"], "--out", str(d / "ma.nc"))
    f["micro_agg"] = str(d / "ma.nc")
    run("alpha-c", f["layer"], "--out", str(d / "ac.nc"))
    f["alpha_c"] = str(d / "ac.nc")
    run("outcomes", f["layer"], "--out", str(d / "o.nc"))
    f["outcomes"] = str(d / "o.nc")
    f["summary"] = str(io.write_netcdf(synthetic_summary(), d / "summary.nc"))
    run("elastic-direct", f["layer"], "--window", "0.05", "0.95", "--margin", "0.5",
        "--out", str(d / "direct.nc"))
    f["direct"] = str(d / "direct.nc")
    run("modes", f["layer"], "--out", str(d / "modes.nc"))
    run("modes-aggregate", str(d / "modes.nc"), "--out", str(d / "modes_agg.nc"))
    f["modes_agg"] = str(d / "modes_agg.nc")
    return f


def _signature(folder: Path):
    """What a run wrote: netCDF variables and attributes (provenance left out), other files'
    bytes."""
    out = {}
    for p in sorted(folder.rglob("*")):
        if not p.is_file():
            continue
        if p.suffix == ".nc":
            ds = io.read_netcdf(p)
            out[str(p.relative_to(folder))] = (
                {k: (v.dims, v.values.tolist()) for k, v in ds.variables.items()},
                {k: str(v) for k, v in ds.attrs.items() if k not in PROVENANCE})
        else:
            out[str(p.relative_to(folder))] = p.read_bytes()
    return out


def _run(cmd, argv, files, folder, capsys):
    folder.mkdir(parents=True)
    fill = dict(files, D=str(folder))
    argv = [a.format(**fill) for a in argv]
    rc = cli.main([cmd] + argv)
    err = capsys.readouterr().err
    if rc:
        return ("refused", rc, err.strip())
    return ("ran", _signature(folder))


def _subcommands():
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices


def test_every_option_has_a_case():
    for cmd, sp in _subcommands().items():
        dests = {a.dest for a in sp._actions if a.option_strings and a.dest != "help"}
        if cmd == "prepare":
            dests -= {f.name for f in dataclasses.fields(PrepareConfig)}
        covered = {c[0] for c in CASES.get(cmd, [])} | OUTPUTS | EXEMPT.get(cmd, set())
        assert dests <= covered, (cmd, sorted(dests - covered))


@pytest.mark.parametrize("cmd,case", [(c, k) for c, cases in CASES.items()
                                      for k in range(len(cases))],
                         ids=[f"{c}-{cases[k][0]}-{k}" for c, cases in CASES.items()
                              for k in range(len(cases))])
def test_option_is_used_or_refused(cmd, case, files, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "0")
    dest, extra, against = CASES[cmd][case]
    base = BASE[cmd]
    if extra and extra[0] == "{flowing}":          # the same command on another layer
        base, extra = [a if a != "{layer}" else "{flowing}" for a in base], extra[1:]
        against = [] if against == ["{flowing}"] else against
    ref = _run(cmd, base + (against or []), files, tmp_path / "ref", capsys)
    new = _run(cmd, base + extra, files, tmp_path / "new", capsys)
    assert ref != new, (cmd, dest, "the option changed nothing")
    if new[0] == "refused":
        assert len(new[2].splitlines()) == 1 and "Traceback" not in new[2]
        flag = "--" + dest.replace("_", "-")
        assert flag in new[2] or dest in new[2] or "expected a" in new[2], new[2]


@pytest.mark.parametrize("extra", [c[1] for c in RESPOND if c[0] != "loads"],
                         ids=[f"{c[0]}-{k}" for k, c in enumerate(RESPOND) if c[0] != "loads"])
def test_respond_batch_reads_the_options_as_respond_does(extra, files, tmp_path, capsys):
    """One batch holding every load point gives respond's profiles, whatever the options."""
    a = _run("respond", BASE["respond"] + extra, files, tmp_path / "a", capsys)
    b = _run("respond-batch", BASE["respond-batch"] + extra, files, tmp_path / "b", capsys)
    assert a[0] == b[0]
    if a[0] == "refused":
        assert a[2].split("error:")[1] == b[2].split("error:")[1]
        return
    va, vb = a[1]["o.nc"][0], b[1]["o.nc"][0]
    for v in ("sigma", "load_grain", "load_depth"):
        assert va[v][0] == vb[v][0], v
        np.testing.assert_array_equal(np.array(va[v][1], float), np.array(vb[v][1], float))


def test_prepare_options_reach_the_config_and_the_code():
    """Each option of incline prepare sets its PrepareConfig field, and the field is read
    by the preparation code (src/incline/prepare, outside the dataclass's declaration)."""
    from incline.prepare.cli import _add_options
    parser = argparse.ArgumentParser()
    _add_options(parser)
    code = "\n".join(p.read_text() for p in (SRC / "prepare").glob("*.py")
                     if p.name != "settings.py")
    settings = (SRC / "prepare" / "settings.py").read_text()
    methods = settings[settings.index("    def model(self)"):]
    names = {f.name for f in dataclasses.fields(PrepareConfig)} - {"prep", "alpha", "n_grains",
                                                                    "seed"}
    for name in names:
        a = next(x for x in parser._actions if x.dest == name)
        p = PARAMETERS[name]
        if p.choices:
            value = next(c for c in p.choices if c != p.default)
        else:
            mid = [0.5 * (p.lo + p.hi)] if p.lo is not None and p.hi is not None else []
            value = next(p.type(v) for v in [p.default * 0.5, p.default * 1.5, p.default + 1,
                                             p.default + 2] + mid
                         if p.ok(p.type(v)) and p.type(v) != p.default)
        args = parser.parse_args([a.option_strings[0], str(value)])
        assert getattr(args, name) != a.default, name
        used = re.search(rf"\bcfg\.{name}\b", code) or re.search(rf"\bself\.{name}\b", methods)
        assert used, f"{name}: accepted by incline prepare but read nowhere"
