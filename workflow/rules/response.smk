# Overload responses of each layer, by batches of load points, and their ensemble per
# (prep, alpha), over the static layers only (flowing ones are counted in the summary).


rule respond:
    input:
        layer=rules.prepare.output.layer,
    output:
        response=f"{RES}/response/{{prep}}/alpha{{alpha}}/seed{{seed}}/batch{{batch}}.nc",
    log:
        f"{LOGS}/respond/{{prep}}/alpha{{alpha}}/seed{{seed}}/batch{{batch}}.log",
    benchmark:
        f"{BENCH}/respond/{{prep}}/alpha{{alpha}}/seed{{seed}}/batch{{batch}}.tsv"
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=resource("respond", "mem_mb"),
        runtime=resource("respond", "runtime"),
    params:
        loads=N_LOADS,
        batch_size=BATCH_SIZE,
        thetas=" ".join(str(t) for t in P["thetas"]),
        method=P["method"],
        w=P["coarse_graining_w"],
        F0=P["F0"],
    shell:
        "NUMBA_NUM_THREADS={threads} incline respond-batch {input.layer}"
        " --batch {wildcards.batch} --batch-size {params.batch_size} --loads {params.loads}"
        " --theta {params.thetas} --method {params.method} --w {params.w} --F0 {params.F0}"
        " --out {output.response} > {log} 2>&1"


rule profiles:
    input:
        responses=lambda wildcards: expand(
            f"{RES}/response/{wildcards.prep}/alpha{wildcards.alpha}/seed{{seed}}/batch{{batch}}.nc",
            seed=static_seeds(wildcards.prep, wildcards.alpha),
            batch=BATCHES,
        ),
    output:
        profiles=f"{RES}/profiles/{{prep}}/alpha{{alpha}}.nc",
    log:
        f"{LOGS}/profiles/{{prep}}/alpha{{alpha}}.log",
    benchmark:
        f"{BENCH}/profiles/{{prep}}/alpha{{alpha}}.tsv"
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=resource("profiles", "mem_mb"),
        runtime=resource("profiles", "runtime"),
    shell:
        "incline profiles {input.responses} --out {output.profiles} > {log} 2>&1"
