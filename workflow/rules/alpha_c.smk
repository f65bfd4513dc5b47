# The unjamming angle: layers on a fine grid of alpha near the transition, several seeds
# each; the fraction that ends static against alpha gives alpha_c and the width.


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
    shell:
        "NUMBA_NUM_THREADS={threads} incline prepare --prep {wildcards.prep}"
        " --alpha {wildcards.alpha} --seed {wildcards.seed} {params.options}"
        " --out {output.layer} > {log} 2>&1"


rule alpha_c:
    input:
        layers=expand(
            f"{RES}/alpha_c/layers/{{{{prep}}}}/alpha{{alpha}}/seed{{seed}}.nc",
            alpha=SCAN_ALPHAS,
            seed=SCAN_SEEDS,
        ),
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
    shell:
        "incline alpha-c {input.layers} --out {output.alpha_c} > {log} 2>&1"
