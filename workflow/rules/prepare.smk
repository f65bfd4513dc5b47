# One layer per (prep, alpha, seed), then the table of their outcomes. That table is a
# checkpoint: whether a layer ends static or flowing decides which layers get responses and
# which (prep, alpha) get profiles and a fit (common.smk, static_seeds()). With
# alpha_fractions the layers' angles wait for the alpha_c scan (common.smk, study_alphas()).


rule prepare:
    output:
        layer=f"{RES}/layers/{{prep}}/alpha{{alpha}}/seed{{seed}}.nc",
    log:
        f"{LOGS}/prepare/{{prep}}/alpha{{alpha}}/seed{{seed}}.log",
    benchmark:
        f"{BENCH}/prepare/{{prep}}/alpha{{alpha}}/seed{{seed}}.tsv"
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=resource("prepare", "mem_mb"),
        runtime=resource("prepare", "runtime"),
    params:
        options=prepare_options(P["n_grains"], P["aspect"], P["max_time"]),
        flow_store=av_flow_store,
    shell:
        "NUMBA_NUM_THREADS={threads} incline prepare --prep {wildcards.prep}"
        " --alpha {wildcards.alpha} --seed {wildcards.seed} {params.options}"
        " {params.flow_store} --out {output.layer} > {log} 2>&1"


checkpoint outcomes:
    input:
        layers=lambda wildcards: layer_paths(),
    output:
        outcomes=f"{RES}/layers/outcomes.nc",
    log:
        f"{LOGS}/outcomes.log",
    benchmark:
        f"{BENCH}/outcomes.tsv"
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=resource("outcomes", "mem_mb"),
        runtime=resource("outcomes", "runtime"),
    shell:
        "incline outcomes {input.layers} --out {output.outcomes} > {log} 2>&1"
