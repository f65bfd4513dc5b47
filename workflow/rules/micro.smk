# Contact-network statistics of each layer, then aggregated over the seeds of a
# (prep, alpha). A flowing layer gives an all-NaN placeholder, counted by the aggregate.


rule micro:
    input:
        layer=rules.prepare.output.layer,
    output:
        micro=f"{RES}/micro/{{prep}}/alpha{{alpha}}/seed{{seed}}.nc",
    log:
        f"{LOGS}/micro/{{prep}}/alpha{{alpha}}/seed{{seed}}.log",
    benchmark:
        f"{BENCH}/micro/{{prep}}/alpha{{alpha}}/seed{{seed}}.tsv"
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=resource("micro", "mem_mb"),
        runtime=resource("micro", "runtime"),
    params:
        epsilon=P["micro_epsilon"],
    shell:
        "incline micro {input.layer} --epsilon {params.epsilon} --allow-flowing"
        " --out {output.micro} > {log} 2>&1"


rule micro_aggregate:
    input:
        micro=expand(
            f"{RES}/micro/{{{{prep}}}}/alpha{{{{alpha}}}}/seed{{seed}}.nc", seed=SEEDS
        ),
    output:
        aggregate=f"{RES}/micro_aggregate/{{prep}}/alpha{{alpha}}.nc",
    log:
        f"{LOGS}/micro_aggregate/{{prep}}/alpha{{alpha}}.log",
    benchmark:
        f"{BENCH}/micro_aggregate/{{prep}}/alpha{{alpha}}.tsv"
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=resource("micro_aggregate", "mem_mb"),
        runtime=resource("micro_aggregate", "runtime"),
    shell:
        "incline micro-aggregate {input.micro} --out {output.aggregate} > {log} 2>&1"
