# The alpha_c study of issue 19 (docs/alpha_c.md): the adaptive alpha_c scan (the rounds of
# alpha_c.smk: bracket, then bisect, incline.prepare.alpha_c.next_angles) for every variant
# of the config's `alpha_c_study` (a named set of `incline prepare` options) and
# preparation. One Layer file per (variant, prep, alpha, seed) and one checkpoint per round,
# so a killed run recomputes only what is missing and every scan runs in parallel with the
# others; each scan is summarised on its own as soon as it ends (study_scan), and the study
# collects those (alpha_c_study_collect) and draws its figure. Target:
#   snakemake --cores 2 --config scale=alpha_c -- alpha_c_study
include: "alpha_c_study_common.smk"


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
        flow_store=av_flow_store,
    shell:
        "NUMBA_NUM_THREADS={threads} incline prepare --prep {wildcards.prep}"
        " --alpha {wildcards.alpha} --seed {wildcards.seed} {params.options}"
        " {params.flow_store} --out {output.layer} > {log} 2>&1"


checkpoint study_round:
    input:
        unpack(study_round_inputs),
    output:
        state=f"{ACS}/rounds/{{variant}}/{{prep}}/round{{round}}.json",
    log:
        f"{LOGS}/alpha_c_study/round/{{variant}}/{{prep}}/round{{round}}.log",
    benchmark:
        f"{BENCH}/alpha_c_study/round/{{variant}}/{{prep}}/round{{round}}.tsv"
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=resource("alpha_c", "mem_mb"),
        runtime=resource("alpha_c", "runtime"),
    params:
        layers=lambda wildcards, input: named(input, "layers"),
        previous=lambda wildcards, input: named(input, "previous", flag="--previous"),
        options=lambda wildcards: cli_options({
            "resolution": STUDY_VARIANTS[wildcards.variant]["resolution"],
            "grid": STUDY["grid"], "max_rounds": STUDY["max_rounds"]}),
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
    benchmark:
        f"{BENCH}/alpha_c_study/scan/{{variant}}/{{prep}}.tsv"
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
        options=lambda wildcards: cli_options({
            "phi_angles": STUDY["phi_angles"],
            "resolution": STUDY_VARIANTS[wildcards.variant]["resolution"]}),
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
    benchmark:
        f"{BENCH}/alpha_c_study/collect.tsv"
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=resource("alpha_c", "mem_mb"),
        runtime=resource("alpha_c", "runtime"),
    params:
        options=cli_options({"phi_angles": STUDY["phi_angles"], "reference": STUDY["reference"]}),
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
    benchmark:
        f"{BENCH}/alpha_c_study/figure.tsv"
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=resource("figures", "mem_mb"),
        runtime=resource("figures", "runtime"),
    params:
        outdir=lambda wildcards, output: os.path.dirname(output.png),
        dpi=P["figures"]["dpi"],
    shell:
        "incline alpha-c-study-figure {input.study} --outdir {params.outdir} --dpi {params.dpi}"
        " > {log} 2>&1"


rule alpha_c_study:
    input:
        rules.alpha_c_study_collect.output.study,
        rules.alpha_c_study_figure.output.png,
