"""The alpha_c study (issue 19): its config read into each variant's options (and refused
where wrong, naming the key), the collect on synthetic outcomes (alpha_c where the
interpolation puts it, the transition's ends, phi and its standard error, a crossing
recovered from a smooth static probability), the dataset's contract, its round trip through
per-scan files, the command's options, the figure's panels, the DAG in dry run and a tiny real
study through Snakemake."""
from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest

from incline import cli
from incline.alpha_c_study import resolve
from incline.alpha_c_study.collect import scan_from_layers, scans_of, study_dataset
from incline.alpha_c_study.table import markdown
from incline.alpha_c_study.trend import log_curve, plateau_curve, thickness_trend, trends
from incline.datasets import DatasetError, check, read
from incline.alpha_c_study.variants import series
from incline.figures.alpha_c_study import figure, groups, hollow_thickness
from incline.io import read_netcdf, write_netcdf
from incline.prepare.alpha_c import scan_round

from test_workflow import copy_workflow, job_counts, snakemake, snakemake_installed

BASE_P = {"n_grains": 200, "aspect": 0.25, "mu": 0.5, "kn": 1000.0, "prepare_options": {},
          "alpha_c_study": {"preps": ["RL", "AV"], "alphas": {"RL": [15, 19], "AV": [15, 19]},
                            "seeds": [0, 1], "max_time": 1000.0, "run": None, "resolution": 0.25,
                            "reference": None, "variants": {}}}


def P_with(variants, **study):
    P = copy.deepcopy(BASE_P)
    P["alpha_c_study"]["variants"] = variants
    P["alpha_c_study"].update(study)
    return P


def test_resolve_merges_the_options_of_a_variant():
    """A variant's options win over the study's max_time, the scale's prepare_options, mu,
    kn, N and aspect; its own preps and bracket replace the study's."""
    P = P_with({"a": {"n_grains": 400, "kn": 1e4, "alphas": [10, 20], "preps": ["RL"],
                      "resolution": 0.5}, "b": None}, run=None)
    P["prepare_options"] = {"restitution": 0.3, "max_time": 50.0}
    out = resolve(P)
    assert out["a"]["preps"] == ["RL"] and out["a"]["alphas"] == {"RL": ["10", "20"]}
    assert out["a"]["options"] == {"n_grains": 400, "aspect": 0.25, "mu": 0.5, "kn": 1e4,
                                   "restitution": 0.3, "max_time": 1000.0}
    assert out["a"]["resolution"] == 0.5 and out["b"]["resolution"] == 0.25
    assert out["b"]["preps"] == ["RL", "AV"] and out["b"]["alphas"]["AV"] == ["15", "19"]
    assert out["b"]["options"]["n_grains"] == 200
    assert list(resolve(P_with({"a": {}, "b": {}}, run=["b"]))) == ["b"]


@pytest.mark.parametrize("variants, study, message", [
    ({"a": {"kn_x": 1}}, {}, r"variants\.a: unknown option\(s\) \['kn_x'\]"),
    ({"a": {"restitution": 1.5}}, {}, r"variants\.a \(RL\).*restitution"),
    ({"a": {"n_grains": 30}}, {}, r"variants\.a \(RL\).*at least 4"),
    ({"a": {"base_spacing": 3.0}}, {}, r"variants\.a \(RL\).*base_spacing"),
    ({"a": {}}, {"run": ["zz"]}, r"alpha_c_study\.run: unknown variant\(s\) \['zz'\]"),
    ({"a": {}}, {"reference": "zz"}, r"alpha_c_study\.reference: 'zz'"),
    ({"a": {}, "b": {}}, {"reference": "a", "run": ["b"]},
     r"alpha_c_study\.run: \['b'\] leaves out the reference variant 'a'"),
    ({"a/b": {}}, {}, r"a variant's name"),
    ({"a": {"resolution": -1}}, {}, r"variants\.a\.resolution = -1"),
])
def test_resolve_refuses_a_bad_variant(variants, study, message):
    with pytest.raises(ValueError, match=message):
        resolve(P_with(variants, **study))


def layer_attrs(alpha, seed, outcome, h=12.0, phi=0.83, prep="RL", n_grains=900, **options):
    a = {"alpha": float(alpha), "seed": seed, "outcome": outcome, "h": h, "phi_bulk": phi,
         "prep": prep, "n_grains": n_grains, "prep_aspect": 0.1667, "L": 72.3,
         "prep_kn": 1000.0, "prep_restitution": 0.5, "prep_kt_over_kn": 0.5, "prep_mu": 0.5,
         "prep_base_spacing": 1.0, "prep_base_d_scale": 1.0, "prep_dt_over_tc": 0.02,
         "prep_max_time": 1000.0}
    a.update({f"prep_{k}": v for k, v in options.items()})
    return a


def synthetic_scan(fractions, seeds=4, variant="v", prep="RL", **kw):
    """Layers with the static fractions ``fractions`` {alpha: f}; phi of seed s at angle a is
    0.80 + 0.01 s + 0.001 a, h 10 + 0.1 s."""
    layers = []
    for a, f in fractions.items():
        n = round(f * seeds)
        for s in range(seeds):
            layers.append(layer_attrs(a, s, "static" if s < n else "flowing", h=10 + 0.1 * s,
                                      phi=0.80 + 0.01 * s + 0.001 * a, prep=prep, **kw))
    return scan_from_layers(variant, prep, layers, {"status": "converged", "round": 3})


def test_collect_gives_the_interpolated_alpha_c_and_the_transition():
    """f = 1, 3/4, 1/4, 0 at 15, 16, 16.5, 17: the crossing of 1/2 between 16 and 16.5 is at
    16.25; the transition runs from 15 (last all static) to 17 (first none), width 2; phi is
    the mean over the static layers at the two lowest angles (15: seeds 0-3; 16: seeds 0-2),
    h over every static layer."""
    ds = study_dataset([synthetic_scan({15: 1.0, 16: 0.75, 16.5: 0.25, 17: 0.0})])
    r = ds.sel(variant="v", prep="RL")
    assert float(r.alpha_c) == pytest.approx(16.25)
    assert float(r.transition_width) == pytest.approx(2.0)
    assert float(r.alpha_all_static) == 15.0 and float(r.alpha_none_static) == 17.0
    phis = [0.80 + 0.01 * s + 0.015 for s in range(4)] + [0.80 + 0.01 * s + 0.016 for s in range(3)]
    assert float(r.phi) == pytest.approx(np.mean(phis))
    assert float(r.phi_se) == pytest.approx(np.std(phis, ddof=1) / math.sqrt(7))
    assert int(r.phi_n) == 7 and float(r.phi_alpha_max) == 16.0
    hs = [10 + 0.1 * s for s in range(4)] + [10 + 0.1 * s for s in range(3)] + [10.0]
    assert float(r.h) == pytest.approx(np.mean(hs))
    np.testing.assert_allclose(r.static_fraction.values, [1, 0.75, 0.25, 0])
    assert str(r.scan_status.values) == "converged" and int(r.scan_rounds) == 4
    check(ds, "AlphaCStudy")


def test_collect_recovers_a_smooth_transition():
    """Outcomes drawn with P(static) = 1 / (1 + exp((alpha - 17.3) / 0.3)), 400 seeds per
    angle every 0.25 deg: the interpolated crossing of 1/2 lies within 0.05 deg of 17.3 (its
    statistical error there is about sqrt(1/4 / 400) / |f'| = 0.025 / 0.83 = 0.03 deg)."""
    rng = np.random.default_rng(0)
    layers = []
    for a in np.arange(15.0, 19.51, 0.25):
        p = 1.0 / (1.0 + math.exp((a - 17.3) / 0.3))
        for s in range(400):
            layers.append(layer_attrs(a, s, "static" if rng.random() < p else "flowing"))
    ds = study_dataset([scan_from_layers("v", "RL", layers)])
    assert abs(float(ds.alpha_c.sel(variant="v", prep="RL")) - 17.3) < 0.05


def test_the_scan_and_the_collect_agree():
    """The adaptive rounds (scan_round, driven by seeds that each stop below their own
    threshold 16.1 + 0.2 s) and the collect of their layers give the same alpha_c, within the
    requested resolution of the seeds' median threshold (16.4)."""
    thresholds = [16.1 + 0.2 * s for s in range(4)]
    state, angles, layers, k = None, [15.0, 19.0], [], 0
    while angles:
        rows = [(a, s, "static" if a < t else "flowing") for a in angles
                for s, t in enumerate(thresholds)]
        layers += [layer_attrs(a, s, o) for a, s, o in rows]
        state = scan_round(state, rows, prep="RL", round_index=k, resolution=0.25, grid=0.25)
        angles, k = state["next"], k + 1
    ds = study_dataset([scan_from_layers("v", "RL", layers, state)])
    ac = float(ds.alpha_c.sel(variant="v", prep="RL"))
    assert ac == pytest.approx(state["alpha_c"])
    assert abs(ac - np.median(thresholds)) <= 0.25


def test_an_option_older_layers_lack_is_at_its_default():
    """A reference scanned before rolling_friction and gg_dt_over_tc existed (its layers do
    not record them) and a later variant at rolling_friction 0.02 that records gg_dt_over_tc
    at its default: the variant differs from the reference in rolling_friction alone (the
    reference ran at the defaults), so it is a one-option sensitivity."""
    ref = synthetic_scan({15: 1.0, 17: 0.0}, variant="ref")
    for k in ("rolling_friction", "gg_dt_over_tc"):
        ref["options"].pop(k, None)
    mu = synthetic_scan({15: 1.0, 18: 0.0}, variant="mu", rolling_friction=0.02,
                        gg_dt_over_tc=0.0)
    ds = study_dataset([ref, mu], reference="ref")
    assert ds.attrs["varied"] == "rolling_friction"
    np.testing.assert_array_equal(ds.option_rolling_friction.values, [0.0, 0.02])
    assert groups(ds)[2] == {"rolling_friction": ["ref", "mu"]}


def test_two_scans_of_one_variant_agree_when_one_predates_an_option():
    """RL scanned before gg_dt_over_tc existed (its layers do not record it) and GG of the
    same variant later, recording it at its default: the same options, one variant. At
    another value the two scans are refused as different."""
    rl = synthetic_scan({14: 1.0, 17: 0.0}, variant="h24", prep="RL")
    rl["options"].pop("gg_dt_over_tc", None)
    gg = synthetic_scan({21: 1.0, 25: 0.0}, variant="h24", prep="GG", gg_dt_over_tc=0.0)
    ds = study_dataset([rl, gg])
    assert list(ds.prep.values) == ["GG", "RL"]
    np.testing.assert_allclose(ds.alpha_c.sel(variant="h24").values, [23.0, 15.5])
    odd = synthetic_scan({21: 1.0, 25: 0.0}, variant="h24", prep="GG", gg_dt_over_tc=0.04)
    with pytest.raises(ValueError, match=r"differ in \['gg_dt_over_tc'\]"):
        study_dataset([rl, odd])


def test_options_varied_between_variants_and_round_trip(tmp_path):
    """option_<name> for the item-4 parameters and whatever the variants vary; the dataset
    written per scan and collected again is the same; a bad value breaks the contract."""
    a = synthetic_scan({15: 1.0, 17: 0.0}, variant="ref")
    b = synthetic_scan({15: 1.0, 16: 0.5, 17: 0.0}, variant="kn", kn=1e4)
    c = synthetic_scan({15: 1.0, 18: 0.0}, variant="sp", base_spacing=1.3, gg_scheme="full")
    ds = study_dataset([a, b, c], reference="ref")
    assert ds.attrs["varied"] == "base_spacing gg_scheme kn"
    np.testing.assert_array_equal(ds.option_kn.values, [1e3, 1e4, 1e3])
    assert list(ds.option_gg_scheme.values) == ["local", "local", "full"]   # absent: default
    assert np.isnan(ds.static_fraction.sel(variant="ref", alpha=16.0, prep="RL"))
    ref, thick, sens = groups(ds)
    assert ref == "ref" and thick == ["ref"] and sens == {"kn": ["ref", "kn"]}  # sp: two options
    paths = []
    for s in (a, b, c):
        paths.append(write_netcdf(study_dataset([s]), tmp_path / f"{s['variant']}.nc"))
    again = study_dataset([x for p in paths for x in scans_of(read(p, "AlphaCStudy"))],
                          reference="ref")
    for v in ds.data_vars:
        assert ds[v].equals(again[v]), v
    bad = ds.copy(deep=True)
    bad["phi"][0, 0] = 1.2
    with pytest.raises(DatasetError, match="phi outside"):
        check(bad, "AlphaCStudy")
    bad = ds.copy(deep=True)
    bad["alpha_c"][0, 0] = 18.0
    with pytest.raises(DatasetError, match="outside its transition"):
        check(bad, "AlphaCStudy")


def test_thickness_variants_and_figure(tmp_path):
    """Variants changing only N and aspect are the thickness series; the figure has the h
    column and one per single-option variant, and is written as PNG and PDF."""
    scans = [synthetic_scan({18: 1.0, 20: 0.0}, variant="h8", n_grains=400),
             synthetic_scan({16: 1.0, 17: 0.0}, variant="h12"),
             synthetic_scan({16: 1.0, 18: 0.0}, variant="e09", restitution=0.9),
             synthetic_scan({16: 1.0, 18: 0.0}, variant="e09", prep="AV", restitution=0.9)]
    ds = study_dataset(scans, reference="h12")
    ref, thick, sens = groups(ds)
    assert thick == ["h8", "h12"] and sens == {"restitution": ["h12", "e09"]}
    fig = figure(ds)
    assert len(fig.axes) == 4
    from incline.figures._common import save
    for p in save(fig, tmp_path, "f"):
        assert p.stat().st_size > 1000


def test_an_option_off_in_the_reference_gets_a_linear_axis():
    """kn over a decade is drawn on a log axis; rolling_friction 0 ... 0.2 (0 in the
    reference, which a log axis cannot show) on a linear one with the reference's point."""
    scans = [synthetic_scan({16: 1.0, 17: 0.0}, variant="h12"),
             synthetic_scan({16: 1.0, 18: 0.0}, variant="kn1e4", kn=1e4),
             synthetic_scan({17: 1.0, 18: 0.0}, variant="mu_r002", rolling_friction=0.02),
             synthetic_scan({20: 1.0, 23: 0.0}, variant="mu_r02", rolling_friction=0.2)]
    ds = study_dataset(scans, reference="h12")
    fig = figure(ds)
    titles = [ax.get_title() for ax in fig.axes[:3]]
    kn, mu = titles.index("kn (reference h12)"), titles.index("rolling_friction (reference h12)")
    assert fig.axes[kn].get_xscale() == "log"
    assert fig.axes[mu].get_xscale() == "linear"
    xs = sorted(x for line in fig.axes[mu].get_lines() for x in line.get_xdata())
    assert xs[0] == 0.0 and xs[-1] == 0.2


def test_a_figure_of_many_options_wraps_onto_further_rows():
    """Thickness and 6 one-option variants: 7 columns, drawn as two blocks of two rows (5
    columns, then 2) with no empty axes left but the first, which holds the thickness column's
    legend; each block's first column carries the labels."""
    opts = {"kn": 1e4, "restitution": 0.9, "kt_over_kn": 1.0, "base_spacing": 1.3,
            "base_d_scale": 1.5, "rolling_friction": 0.1}
    scans = [synthetic_scan({16: 1.0, 17: 0.0}, variant="h12")]
    scans += [synthetic_scan({16: 1.0, 18: 0.0}, variant=k, **{k: v}) for k, v in opts.items()]
    fig = figure(study_dataset(scans, reference="h12"))
    spare = [ax for ax in fig.axes if not ax.axison]
    assert len(spare) == 1 and spare[0].get_legend() is not None
    assert fig.axes[0].get_legend() is None
    data = [ax for ax in fig.axes if ax.axison]
    assert len(data) == 2 * 7
    rows = sorted({round(ax.get_position().y0, 3) for ax in data})
    assert len(rows) == 4
    labelled = [ax for ax in fig.axes if ax.get_ylabel()]
    assert sorted(ax.get_ylabel() for ax in labelled) == ["alpha_c (deg)"] * 2 + ["phi_bulk"] * 2


def test_a_choice_varied_by_a_variant_gets_a_categorical_column():
    """An option whose values are words (the AV arrest mode) is drawn on one tick per value,
    the reference's first, each scan at its own tick."""
    scans = [synthetic_scan({16: 1.0, 17: 0.0}, variant="h12", prep="AV", av_arrest="damp_release"),
             synthetic_scan({20: 1.0, 22: 0.0}, variant="until", prep="AV", av_arrest="until_static"),
             synthetic_scan({16: 1.0, 17.5: 0.0}, variant="zero", prep="AV",
                            av_arrest="zero_velocities")]
    ds = study_dataset(scans, reference="h12")
    assert groups(ds)[2] == {"av_arrest": ["h12", "until", "zero"]}
    fig = figure(ds)
    ax = fig.axes[1]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["damp_release", "until_static",
                                                            "zero_velocities"]
    x, y = ax.lines[0].get_data()
    np.testing.assert_array_equal(x, [0.0, 1.0, 2.0])
    assert list(y) == [float(ds.alpha_c.sel(variant=v, prep="AV")) for v in ("h12", "until", "zero")]


def test_refusals():
    with pytest.raises(ValueError, match="given twice"):
        study_dataset([synthetic_scan({15: 1.0}), synthetic_scan({15: 1.0})])
    with pytest.raises(ValueError, match="reference 'x'"):
        study_dataset([synthetic_scan({15: 1.0})], reference="x")
    with pytest.raises(ValueError, match="differ in"):
        scan_from_layers("v", "RL", [layer_attrs(15, 0, "static"),
                                     layer_attrs(16, 0, "static", kn=2e3)])
    with pytest.raises(ValueError, match="a layer of AV given as RL"):
        scan_from_layers("v", "RL", [layer_attrs(15, 0, "static", prep="AV")])


# ------------------------------------------------------------------ the commands
@pytest.fixture(scope="module")
def layer_files(tmp_path_factory):
    """One real static layer (RL, N = 60) and copies of it standing for a scan's other
    layers (their attributes changed: the collect reads only attributes)."""
    from incline.prepare.api import prepare_to_file
    from incline.prepare.settings import PrepareConfig
    d = tmp_path_factory.mktemp("acs")
    cfg = PrepareConfig(prep="RL", alpha=10.0, n_grains=60, seed=0, aspect=0.5, max_time=100.0)
    base = read_netcdf(prepare_to_file(cfg, d / "l.nc"))
    files = []
    for a, s, o in [(10, 0, "static"), (10, 1, "static"), (14, 0, "static"), (14, 1, "flowing"),
                    (18, 0, "flowing"), (18, 1, "flowing")]:
        lay = base.copy()
        lay.attrs.update(alpha=float(a), seed=s, outcome=o)
        files.append(str(write_netcdf(lay, d / f"a{a}s{s}.nc")))
    state = d / "state.json"
    state.write_text(json.dumps({"status": "converged", "round": 1}))
    return files, str(state), d


@pytest.mark.parametrize("extra", [["--reference", "v"], ["--phi-angles", "1"],
                                   ["--resolution", "0.5"], ["--scan", "w", "RL", "{f0}"],
                                   ["--scans", "{other}"]])
def test_collect_command_options_change_the_output(extra, layer_files, tmp_path, capsys):
    files, state, d = layer_files
    other = tmp_path / "other.nc"
    assert cli.main(["alpha-c-study", "--scan", "z", "RL", files[0], "--out", str(other)]) == 0
    base = ["alpha-c-study", "--scan", "v", "RL", state, *files]
    extra = [e.format(f0=files[0], other=other) for e in extra]
    assert cli.main(base + ["--out", str(tmp_path / "a.nc")]) == 0
    assert cli.main(base + extra + ["--out", str(tmp_path / "b.nc")]) == 0
    a, b = read(tmp_path / "a.nc", "AlphaCStudy"), read(tmp_path / "b.nc", "AlphaCStudy")
    assert not a.identical(b)
    r = a.sel(variant="v", prep="RL")
    assert float(r.alpha_c) == pytest.approx(14.0)  # f = 1, 1/2, 0 at 10, 14, 18
    assert str(r.scan_status.values) == "converged" and int(r.scan_rounds) == 2
    assert "v RL: N = 60" in capsys.readouterr().out


def test_collect_command_replace_takes_the_later_scan(layer_files, tmp_path, capsys):
    """A scan rerun (here: one layer flowing where it was static) given again by a later
    --scans file is refused as given twice; with --replace the later one is the study's,
    the other scans kept."""
    files, state, d = layer_files
    old, new, keep = (tmp_path / f"{n}.nc" for n in ("old", "new", "keep"))
    assert cli.main(["alpha-c-study", "--scan", "v", "RL", state, *files, "--scan", "w", "RL",
                     files[0], "--out", str(old)]) == 0
    lay = read_netcdf(files[2])
    lay.attrs.update(outcome="flowing")
    rerun = str(write_netcdf(lay, tmp_path / "a14s0_rerun.nc"))
    assert cli.main(["alpha-c-study", "--scan", "v", "RL", state, *files[:2], rerun, *files[3:],
                     "--out", str(new)]) == 0
    assert cli.main(["alpha-c-study", "--scans", str(old), str(new), "--out", str(keep)]) == 2
    assert "given twice" in capsys.readouterr().err
    assert cli.main(["alpha-c-study", "--scans", str(old), str(new), "--replace",
                     "--out", str(keep)]) == 0
    assert "replaced: v RL (6 layers)" in capsys.readouterr().out
    ds = read(keep, "AlphaCStudy")
    assert sorted(str(v) for v in ds.variant.values) == ["v", "w"]
    assert int(ds.n_static.sel(variant="v", prep="RL", alpha=14.0)) == 0   # the rerun's
    assert float(ds.alpha_c.sel(variant="v", prep="RL")) == pytest.approx(12.0)  # f 1, 0 at 10, 14


def test_collect_command_refuses_on_one_line(layer_files, tmp_path, capsys):
    files, _, _ = layer_files
    assert cli.main(["alpha-c-study", "--scan", "v", "AV", files[0],
                     "--out", str(tmp_path / "o.nc")]) == 2
    assert cli.main(["alpha-c-study", "--out", str(tmp_path / "o.nc")]) == 2
    assert cli.main(["alpha-c-study", "--scan", "v", "RL", files[0], "--phi-angles", "0",
                     "--out", str(tmp_path / "o.nc")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) >= 3 and all("Traceback" not in e for e in err)
    assert "a layer of RL given as AV" in err[0] and "--scan or --scans" in err[1]
    assert "--phi-angles" in err[-1]


def test_figure_command(layer_files, tmp_path):
    files, state, _ = layer_files
    study = tmp_path / "s.nc"
    assert cli.main(["alpha-c-study", "--scan", "v", "RL", state, *files, "--out", str(study)]) == 0
    assert cli.main(["alpha-c-study-figure", str(study), "--outdir", str(tmp_path / "f"),
                     "--dpi", "60"]) == 0
    small = (tmp_path / "f" / "alpha_c_study.png").stat().st_size
    assert cli.main(["alpha-c-study-figure", str(study), "--outdir", str(tmp_path / "f"),
                     "--name", "big", "--dpi", "200"]) == 0
    assert (tmp_path / "f" / "big.png").stat().st_size > small
    assert (tmp_path / "f" / "big.pdf").exists()


# ------------------------------------------------------------------ the workflow
SUBSET = "alpha_c_study={preps: [RL, AV], run: [h8, h12, kn1e4]}"


@pytest.mark.usefixtures(snakemake_installed.__name__)
def test_dry_run_starts_every_scan(tmp_path):
    """scale=alpha_c, 3 variants x 2 preparations: round 0 of each scan (2 angles x 4 seeds)
    is in the DAG at once (the scans run in parallel); the later rounds wait; the study's
    shell commands carry each variant's options."""
    wf = copy_workflow(tmp_path)
    out = snakemake(wf, "-n", "-p", "--cores", "2", "--config", "scale=alpha_c", SUBSET,
                    "--", "alpha_c_study")
    text = out.stdout + out.stderr
    counts = job_counts(text)
    assert counts["study_prepare"] == 3 * 2 * 2 * 4
    assert counts["study_round"] == 6 and counts["study_scan"] == 6
    assert counts["alpha_c_study_collect"] == 1 and counts["alpha_c_study_figure"] == 1
    assert "--kn 10000 " in text and "layers/kn1e4/AV/alpha15/seed3.nc" in text
    assert "--n-grains 400 " in text and "layers/h8/RL/alpha22/seed0.nc" in text


@pytest.mark.usefixtures(snakemake_installed.__name__)
def test_bad_variant_refused_before_any_job(tmp_path):
    wf = copy_workflow(tmp_path)
    out = snakemake(wf, "-n", "--cores", "2", "--config", "scale=alpha_c",
                    "alpha_c_study={variants: {h8: {kt_over_kn: 20}}}", "--", "alpha_c_study",
                    check=False)
    assert out.returncode != 0
    assert "alpha_c_study.variants.h8 (GG)" in out.stdout + out.stderr
    assert "kt_over_kn" in out.stdout + out.stderr


TINY = ("alpha_c_study={preps: [RL], seeds: [0], resolution: 16, max_rounds: 3,"
        " max_time: 60, alphas: [5, 35], reference: a, run: [a, b],"
        " variants: {a: {n_grains: 60, aspect: 0.5}, b: {n_grains: 60, aspect: 0.5,"
        " restitution: 0.2}}}")


@pytest.mark.slow
@pytest.mark.usefixtures(snakemake_installed.__name__)
def test_tiny_study_runs_end_to_end(tmp_path):
    """Two variants (RL, N = 60), 1 seed, 16 deg resolution: each scan's rounds, its layers
    with the variant's options, the study's dataset agreeing with the rounds' states, the
    figure; a second run has nothing to do."""
    wf = copy_workflow(tmp_path)
    snakemake(wf, "--cores", "2", "--config", "scale=alpha_c", TINY, "--", "alpha_c_study")
    acs = wf / "results/alpha_c/alpha_c_study"
    ds = read(acs / "study.nc", "AlphaCStudy")
    assert list(ds.variant.values) == ["a", "b"] and ds.attrs["varied"] == "restitution"
    for v, e in (("a", 0.5), ("b", 0.2)):
        rounds = sorted(acs.glob(f"rounds/{v}/RL/round*.json"), key=lambda p: int(p.stem[5:]))
        state = json.loads(rounds[-1].read_text())
        assert state["next"] == []
        r = ds.sel(variant=v, prep="RL")
        assert str(r.scan_status.values) == state["status"]
        n = sum(c[1] for c in state["counts"].values())
        assert float(r.n_runs.sum()) == n == len(list(acs.glob(f"layers/{v}/RL/alpha*/seed*.nc")))
        if state["alpha_c"] is not None:
            assert float(r.alpha_c) == pytest.approx(state["alpha_c"])
        lay = read_netcdf(next(acs.glob(f"layers/{v}/RL/alpha*/seed0.nc")))
        assert lay.attrs["prep_restitution"] == e and lay.attrs["n_grains"] == 60
        assert lay.attrs["prep_max_time"] == 60
    assert (acs / "figures/alpha_c_study.png").exists()
    # every job's CPU is in the run's benchmark files (results/<scale>/run.json sums them)
    bench = wf / "results/alpha_c/benchmarks/alpha_c_study"
    for v in ("a", "b"):
        n_rounds = len(list(acs.glob(f"rounds/{v}/RL/round*.json")))
        assert len(list(bench.glob(f"round/{v}/RL/round*.tsv"))) == n_rounds
        assert (bench / f"scan/{v}/RL.tsv").exists()
        assert len(list(bench.glob(f"prepare/{v}/RL/alpha*/seed0.tsv"))) == len(
            list(acs.glob(f"layers/{v}/RL/alpha*/seed0.nc")))
    assert (bench / "collect.tsv").exists() and (bench / "figure.tsv").exists()
    again = snakemake(wf, "-n", "--cores", "2", "--config", "scale=alpha_c", TINY, "--",
                      "alpha_c_study")
    assert "Nothing to be done" in again.stdout + again.stderr


def test_an_option_a_preparation_never_reads_is_no_change_for_it():
    """h24 differs from h12 in N and in AV's flow angle: a thickness variant for RL and GG
    (which never read av_* options), not for AV. A variant that also cuts RL's rain into
    slices is drawn hollow against h for RL and AV (which start from the rain), and for GG
    (which never rains) is a plain thickness variant."""
    scans = []
    for prep in ("GG", "RL", "AV"):
        scans += [synthetic_scan({15: 1.0, 17: 0.0}, variant="h12", prep=prep, av_flow_alpha=20.0,
                                 rl_slices=1),
                  synthetic_scan({14: 1.0, 16: 0.0}, variant="h24", prep=prep, n_grains=3600,
                                 av_flow_alpha=18.0, rl_slices=1),
                  synthetic_scan({13: 1.0, 15: 0.0}, variant="s", prep=prep, n_grains=3600,
                                 av_flow_alpha=20.0, rl_slices=2)]
    ds = study_dataset(scans, reference="h12")
    assert groups(ds, "RL")[1] == ["h12", "h24"] and groups(ds, "GG")[1] == ["h12", "h24", "s"]
    assert groups(ds, "AV")[1] == ["h12"] and groups(ds)[1] == ["h12"]
    assert hollow_thickness(ds, "RL") == ["s"] and hollow_thickness(ds, "AV") == ["s"]
    assert hollow_thickness(ds, "GG") == []
    ax = figure(ds).axes[0]
    labels = ax.get_legend_handles_labels()[1]
    assert "RL, rain in slices" in labels and "GG, rain in slices" not in labels


def _thickness_study(alpha_of_h, hs=(8.0, 12.0, 24.0, 48.0)):
    """A study whose RL thickness variants have alpha_c = alpha_of_h(h) exactly at h (their
    scans' alpha_c and h overwritten), with a one-option variant beside them."""
    scans = [synthetic_scan({14: 1.0, 19: 0.0}, variant=f"h{int(h)}", n_grains=int(1.03 * h * h * 6))
             for h in hs]
    scans.append(synthetic_scan({14: 1.0, 19: 0.0}, variant="e09", n_grains=int(1.03 * 144 * 6),
                                restitution=0.9))
    ds = study_dataset(scans, reference="h12")
    for h in hs:
        ds["h"].loc[{"variant": f"h{int(h)}", "prep": "RL"}] = h
        ds["alpha_c"].loc[{"variant": f"h{int(h)}", "prep": "RL"}] = alpha_of_h(h)
    ds["alpha_c"].loc[{"variant": "e09", "prep": "RL"}] = 18.5   # not a thickness variant
    return ds


def test_the_thickness_trend_recovers_the_plateau_form():
    """alpha_c(h) made by tan alpha_c = tan 14 deg + 0.6 / h: the plateau fit gives 14 deg and
    0.6 <d> back with no residual, the logarithmic fit does not; the one-option variant is
    left out, and the table and the figure carry the trend."""
    ds = _thickness_study(lambda h: float(plateau_curve(14.0, 0.6, h)))
    t = thickness_trend(ds, "RL")
    assert t["variants"] == ["h8", "h12", "h24", "h48"]
    assert t["alpha_inf"] == pytest.approx(14.0, abs=1e-9) and t["c"] == pytest.approx(0.6, abs=1e-9)
    assert t["plateau_max"] < 1e-9 and t["log_max"] > 0.05
    assert "- trend RL (h: alpha_c) 8.0: " in markdown(ds)
    labels = figure(ds).axes[0].get_legend_handles_labels()[1]
    assert any(lab.startswith("RL: tan alpha_inf + c/h, alpha_inf 14.0") for lab in labels)


def test_the_thickness_trend_recovers_the_logarithmic_form():
    """alpha_c(h) made by tan alpha_c = 0.5 - 0.06 ln h: the logarithmic fit gives it back
    (its fall per doubling of h is the curve's own), the plateau fit leaves residuals; with
    two thicknesses there is no trend."""
    ds = _thickness_study(lambda h: float(log_curve(0.5, 0.06, h)))
    t = thickness_trend(ds, "RL")
    assert t["a"] == pytest.approx(0.5, abs=1e-9) and t["b"] == pytest.approx(0.06, abs=1e-9)
    mid = math.sqrt(8.0 * 48.0)
    assert t["per_doubling"] == pytest.approx(float(log_curve(0.5, 0.06, mid) - log_curve(0.5, 0.06, 2 * mid)))
    assert t["log_max"] < 1e-9 and t["plateau_max"] > 0.05
    assert thickness_trend(_thickness_study(lambda h: 16.0, hs=(8.0, 12.0)), "RL") is None


def test_a_thickness_series_at_another_stiffness_has_its_own_trend():
    """Variants at kn = 1e4 at three sizes (k12 of the reference's size, k24, k48) are a
    series of their own (variants.series), apart from the reference's (kn 1e3 at h 8-24); a
    kn = 1e5 variant at one size is none. Each series' trend gives back the plateau form it
    was made from, the table carries both lines, the figure draws the series, and k12 is
    still a point of the kn column."""
    ref_curve = lambda h: float(plateau_curve(14.0, 0.6, h))
    stiff_curve = lambda h: float(plateau_curve(15.0, 0.4, h))
    scans, truth = [], {}
    for name, h, kn, curve in (("h8", 8.0, 1e3, ref_curve), ("h12", 12.0, 1e3, ref_curve),
                               ("h24", 24.0, 1e3, ref_curve), ("k12", 12.0, 1e4, stiff_curve),
                               ("k24", 24.0, 1e4, stiff_curve), ("k48", 48.0, 1e4, stiff_curve),
                               ("k5", 12.0, 1e5, stiff_curve)):
        scans.append(synthetic_scan({14: 1.0, 19: 0.0}, variant=name, kn=kn,
                                    n_grains=int(1.03 * h * h * 6)))
        truth[name] = (h, curve(h))
    ds = study_dataset(scans, reference="h12")
    for name, (h, a) in truth.items():
        ds["h"].loc[{"variant": name, "prep": "RL"}] = h
        ds["alpha_c"].loc[{"variant": name, "prep": "RL"}] = a
    assert series(ds, "RL") == [("kn 10000", ["k12", "k24", "k48"])]
    # one thickness at two periods (N aspect alike: h24 and h24_L2h) is not a series
    two_periods = [synthetic_scan({14: 1.0, 19: 0.0}, variant=v, kn=2e4, n_grains=n, prep_aspect=a)
                   for v, n, a in (("m24", 3600, 1 / 6), ("m24L", 1200, 0.5))]
    assert series(study_dataset(scans + two_periods, reference="h12"), "RL") == series(ds, "RL")
    ref_t, stiff_t = trends(ds, "RL")
    assert ref_t["variants"] == ["h8", "h12", "h24"] and ref_t["label"] == ""
    assert ref_t["alpha_inf"] == pytest.approx(14.0, abs=1e-9)
    assert stiff_t["variants"] == ["k12", "k24", "k48"]
    assert stiff_t["alpha_inf"] == pytest.approx(15.0, abs=1e-9) and stiff_t["c"] == pytest.approx(0.4, abs=1e-9)
    text = markdown(ds)
    assert "- trend RL (h: alpha_c) 8.0: " in text and "- trend RL at kn 10000 (h: alpha_c) 12.0: " in text
    fig = figure(ds)
    assert "RL, kn 10000" in fig.axes[0].get_legend_handles_labels()[1]
    assert groups(ds, "RL")[2]["kn"] == ["h12", "k12", "k5"]


def test_a_variant_without_a_scan_of_a_preparation_gives_it_no_column():
    """An AV-only variant changing av_arrest and max_time changes, for RL (which never reads
    av_*), max_time alone; with no RL scan it gives RL no max_time column, and the figure none."""
    scans = [synthetic_scan({15: 1.0, 17: 0.0}, variant="h12", prep=p) for p in ("RL", "AV")]
    scans.append(synthetic_scan({20: 1.0, 22: 0.0}, variant="long", prep="AV",
                                av_arrest="until_static", max_time=3000.0))
    ds = study_dataset(scans, reference="h12")
    assert groups(ds, "RL")[2] == {} and groups(ds, "AV")[2] == {}
    axes = figure(ds).axes
    assert len(axes) == 2 and axes[0].get_title() == "thickness"   # alpha_c and phi against h
