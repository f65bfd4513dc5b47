# The alpha_c study of issue 19 (docs/alpha_c.md): the adaptive alpha_c scan (the rounds of
# alpha_c.smk: bracket, then bisect, incline.prepare.alpha_c.next_angles) for every variant
# of the config's `alpha_c_study` (a named set of `incline prepare` options) and
# preparation. One Layer file per (variant, prep, alpha, seed) and one checkpoint per round,
# so a killed run recomputes only what is missing and every scan runs in parallel with the
# others; each scan is summarised on its own as soon as it ends (study_scan), and the study
# collects those (alpha_c_study_collect) and draws its figure. Target:
#   snakemake --cores 2 --config scale=alpha_c -- alpha_c_study
import math

from incline.alpha_c_study import resolve as _resolve_study

try:
    STUDY_VARIANTS = _resolve_study(P)
except ValueError as exc:
    raise WorkflowError(f"config: {exc}") from None
STUDY = P["alpha_c_study"]
STUDY_SEEDS = [str(s) for s in STUDY["seeds"]]
ACS = f"{RES}/alpha_c_study"


wildcard_constraints:
    variant=r"[A-Za-z0-9][A-Za-z0-9_-]*",


def _study_layer_resources():
    """{(variant, prep): {mem_mb, runtime}} of the study's layers: prepare_scan's cost model
    (workflow/resources.yaml) at the variant's N and max_time, the runtime times the number
    of steps against the model's (the time step follows the contact time, which scales as
    kn^-1/2); the config's `resources: {prepare_scan: ...}` wins."""
    from incline.parameters import PARAMETERS

    out = {}
    for v, spec in STUDY_VARIANTS.items():
        o = spec["options"]
        Pv = settings.merge(P, {"alpha_c": {"preps": spec["preps"], "n_grains": o["n_grains"],
                                            "max_time": o["max_time"]}})
        derived = _resources.predict(_resources.load(RESOURCE_MODELS), Pv)["prepare_scan"]
        steps = (o.get("kn", P["kn"]) / PARAMETERS["kn"].default) ** 0.5 * (
            PARAMETERS["dt_over_tc"].default / o.get("dt_over_tc", PARAMETERS["dt_over_tc"].default))
        for prep in spec["preps"]:
            r = {"mem_mb": int(derived[prep]["mem_mb"]),
                 "runtime": int(math.ceil(derived[prep]["runtime"] * max(1.0, steps)))}
            r.update({k: int(x) for k, x in P["resources"].get("prepare_scan", {}).items()})
            out[v, prep] = r
    return out


STUDY_RESOURCES = _study_layer_resources()


def study_resource(key):
    return lambda wildcards: STUDY_RESOURCES[wildcards.variant, wildcards.prep][key]


def study_layers(wildcards, angles):
    return [
        f"{ACS}/layers/{wildcards.variant}/{wildcards.prep}/alpha{a}/seed{s}.nc"
        for a in angles
        for s in STUDY_SEEDS
    ]


def study_state(wildcards, last=None):
    return round_state(checkpoints.study_round, last, variant=wildcards.variant,
                       prep=wildcards.prep)


def study_round_inputs(wildcards):
    """Round ``round`` of the scan of (variant, prep): round 0 the variant's bracket, else
    the angles the round before proposed, and the state after the round before."""
    k = int(wildcards.round)
    if k == 0:
        return {"layers": study_layers(wildcards, STUDY_VARIANTS[wildcards.variant]["alphas"][wildcards.prep])}
    previous, state = study_state(wildcards, last=k - 1)
    return {"previous": previous, "layers": study_layers(wildcards, [afmt(a) for a in state["next"]])}


def study_scan_inputs(wildcards):
    """Every layer of the scan of (variant, prep) and its final state (waits for the rounds)."""
    path, state = study_state(wildcards)
    return {"state": path, "layers": study_layers(wildcards, list(state["counts"]))}


def study_scans(wildcards):
    if not STUDY_VARIANTS:
        raise WorkflowError("config: alpha_c_study defines no variant to run (alpha_c_study."
                            "variants, alpha_c_study.run); the scale alpha_c has the study's")
    return [f"{ACS}/scans/{v}/{p}.nc" for v, spec in STUDY_VARIANTS.items() for p in spec["preps"]]


rule study_prepare:
    output:
        layer=f"{ACS}/layers/{{variant}}/{{prep}}/alpha{{alpha}}/seed{{seed}}.nc",
    log:
        f"{LOGS}/alpha_c_study/prepare/{{variant}}/{{prep}}/alpha{{alpha}}/seed{{seed}}.log",
    benchmark:
        f"{BENCH}/alpha_c_study/prepare/{{variant}}/{{prep}}/alpha{{alpha}}/seed{{seed}}.tsv"
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=study_resource("mem_mb"),
        runtime=study_resource("runtime"),
    params:
        options=lambda wildcards: cli_options(STUDY_VARIANTS[wildcards.variant]["options"]),
    shell:
        "NUMBA_NUM_THREADS={threads} incline prepare --prep {wildcards.prep}"
        " --alpha {wildcards.alpha} --seed {wildcards.seed} {params.options}"
        " --out {output.layer} > {log} 2>&1"


checkpoint study_round:
    input:
        unpack(study_round_inputs),
    output:
        state=f"{ACS}/rounds/{{variant}}/{{prep}}/round{{round}}.json",
    log:
        f"{LOGS}/alpha_c_study/round/{{variant}}/{{prep}}/round{{round}}.log",
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=resource("alpha_c", "mem_mb"),
        runtime=resource("alpha_c", "runtime"),
    params:
        layers=lambda wildcards, input: named(input, "layers"),
        previous=lambda wildcards, input: named(input, "previous", flag="--previous"),
        options=cli_options({k: STUDY[k] for k in ("resolution", "grid", "max_rounds")}),
    shell:
        "incline alpha-c-round {params.layers} --prep {wildcards.prep}"
        " --round {wildcards.round} {params.previous} {params.options}"
        " --out {output.state} > {log} 2>&1"


rule study_scan:
    input:
        unpack(study_scan_inputs),
    output:
        scan=f"{ACS}/scans/{{variant}}/{{prep}}.nc",
    log:
        f"{LOGS}/alpha_c_study/scan/{{variant}}/{{prep}}.log",
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=resource("alpha_c", "mem_mb"),
        runtime=resource("alpha_c", "runtime"),
    params:
        files=lambda wildcards, input: " ".join(
            [named(input, "state"), named(input, "layers")] if "state" in input.keys()
            else list(input)),
        options=cli_options({"phi_angles": STUDY["phi_angles"], "resolution": STUDY["resolution"]}),
    shell:
        "incline alpha-c-study --scan {wildcards.variant} {wildcards.prep} {params.files}"
        " {params.options} --out {output.scan} > {log} 2>&1"


rule alpha_c_study_collect:
    input:
        scans=study_scans,
    output:
        study=f"{ACS}/study.nc",
    log:
        f"{LOGS}/alpha_c_study/collect.log",
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=resource("alpha_c", "mem_mb"),
        runtime=resource("alpha_c", "runtime"),
    params:
        options=cli_options({"phi_angles": STUDY["phi_angles"], "resolution": STUDY["resolution"],
                             "reference": STUDY["reference"]}),
    shell:
        "incline alpha-c-study --scans {input.scans} {params.options}"
        " --out {output.study} > {log} 2>&1"


rule alpha_c_study_figure:
    input:
        study=rules.alpha_c_study_collect.output.study,
    output:
        png=f"{ACS}/figures/alpha_c_study.png",
        pdf=f"{ACS}/figures/alpha_c_study.pdf",
    log:
        f"{LOGS}/alpha_c_study/figure.log",
    conda:
        "../envs/incline.yaml"
    threads: 1
    params:
        outdir=f"{ACS}/figures",
        dpi=P["figures"]["dpi"],
    shell:
        "incline alpha-c-study-figure {input.study} --outdir {params.outdir} --dpi {params.dpi}"
        " > {log} 2>&1"


rule alpha_c_study:
    input:
        rules.alpha_c_study_collect.output.study,
        rules.alpha_c_study_figure.output.png,
