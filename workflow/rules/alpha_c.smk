# The unjamming angle, one adaptive scan per preparation, in rounds: each round prepares
# layers at a few angles with every seed of the scan, then a checkpoint (alpha_c_round)
# adds their outcomes to the round before's and chooses the next round's angles (widen the
# bracket, then bisect the crossing of the static fraction through 1/2;
# incline.prepare.alpha_c.next_angles). The first round that proposes no angles ends the
# scan; alpha_c reads all its layers. The layers have the study's N, aspect and max_time
# unless alpha_c sets them. Their input functions are in common.smk (scan_round_inputs,
# scan_inputs).


rule prepare_scan:
    output:
        layer=f"{RES}/alpha_c/layers/{{prep}}/alpha{{alpha}}/seed{{seed}}.nc",
    log:
        f"{LOGS}/prepare_scan/{{prep}}/alpha{{alpha}}/seed{{seed}}.log",
    benchmark:
        f"{BENCH}/prepare_scan/{{prep}}/alpha{{alpha}}/seed{{seed}}.tsv"
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=resource("prepare_scan", "mem_mb"),
        runtime=resource("prepare_scan", "runtime"),
    params:
        options=prepare_options(SCAN["n_grains"], SCAN["aspect"], SCAN["max_time"]),
        flow_store=av_flow_store,
    shell:
        "NUMBA_NUM_THREADS={threads} incline prepare --prep {wildcards.prep}"
        " --alpha {wildcards.alpha} --seed {wildcards.seed} {params.options}"
        " {params.flow_store} --out {output.layer} > {log} 2>&1"


checkpoint alpha_c_round:
    input:
        unpack(scan_round_inputs),
    output:
        state=f"{RES}/alpha_c/rounds/{{prep}}/round{{round}}.json",
    log:
        f"{LOGS}/alpha_c_round/{{prep}}/round{{round}}.log",
    benchmark:
        f"{BENCH}/alpha_c_round/{{prep}}/round{{round}}.tsv"
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=resource("alpha_c", "mem_mb"),
        runtime=resource("alpha_c", "runtime"),
    params:
        layers=lambda wildcards, input: named(input, "layers"),
        previous=lambda wildcards, input: named(input, "previous", flag="--previous"),
        options=settings.cli_options(
            {k: SCAN[k] for k in ("resolution", "grid", "max_rounds")}
        ),
    shell:
        "incline alpha-c-round {params.layers} --prep {wildcards.prep}"
        " --round {wildcards.round} {params.previous} {params.options}"
        " --out {output.state} > {log} 2>&1"


rule alpha_c:
    input:
        unpack(scan_inputs),
    output:
        alpha_c=f"{RES}/alpha_c/{{prep}}.nc",
    log:
        f"{LOGS}/alpha_c/{{prep}}.log",
    benchmark:
        f"{BENCH}/alpha_c/{{prep}}.tsv"
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=resource("alpha_c", "mem_mb"),
        runtime=resource("alpha_c", "runtime"),
    params:
        layers=lambda wildcards, input: named(input, "layers"),
        state=lambda wildcards, input: named(input, "state", flag="--state"),
    shell:
        "incline alpha-c {params.layers} {params.state} --out {output.alpha_c} > {log} 2>&1"
