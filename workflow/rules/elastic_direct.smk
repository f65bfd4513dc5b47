# The elastic tensor of each static layer measured directly from its tangent stiffness
# (incline elastic-direct: bulk window, affine boundary, relaxed inside), and its aggregate
# per (prep, alpha) with a bootstrap over layers (docs/elastic.md, "Direct tensor").

include: "elastic_direct_common.smk"


rule elastic_direct:
    input:
        layer=rules.prepare.output.layer,
    output:
        direct=f"{RES}/elastic_direct/{{prep}}/alpha{{alpha}}/seed{{seed}}.nc",
    log:
        f"{LOGS}/elastic_direct/{{prep}}/alpha{{alpha}}/seed{{seed}}.log",
    benchmark:
        f"{BENCH}/elastic_direct/{{prep}}/alpha{{alpha}}/seed{{seed}}.tsv"
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=direct_resource("elastic_direct", "mem_mb"),
        runtime=direct_resource("elastic_direct", "runtime"),
    params:
        window=" ".join(str(v) for v in ED["window"]),
        margin=ED["margin"],
    shell:
        "incline elastic-direct {input.layer} --window {params.window} --margin {params.margin}"
        " --out {output.direct} > {log} 2>&1"


rule elastic_direct_aggregate:
    input:
        direct=lambda wildcards: expand(
            f"{RES}/elastic_direct/{wildcards.prep}/alpha{wildcards.alpha}/seed{{seed}}.nc",
            seed=static_seeds(wildcards.prep, wildcards.alpha),
        ),
    output:
        aggregate=f"{RES}/elastic_direct_aggregate/{{prep}}/alpha{{alpha}}.nc",
    log:
        f"{LOGS}/elastic_direct_aggregate/{{prep}}/alpha{{alpha}}.log",
    benchmark:
        f"{BENCH}/elastic_direct_aggregate/{{prep}}/alpha{{alpha}}.tsv"
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=direct_resource("elastic_direct_aggregate", "mem_mb"),
        runtime=direct_resource("elastic_direct_aggregate", "runtime"),
    params:
        n_boot=ED["n_boot"],
    shell:
        "incline elastic-direct-aggregate {input.direct} --n-boot {params.n_boot}"
        " --out {output.aggregate} > {log} 2>&1"
