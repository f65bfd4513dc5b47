# The elastic tensor of each static layer measured directly from its tangent stiffness
# (incline elastic-direct: bulk window, affine boundary, relaxed inside), and its aggregate
# per (prep, alpha) with a bootstrap over layers (docs/elastic.md, "Direct tensor").

ED = P["elastic_direct"]


def direct_resource(rule, key):
    """The config's resources entry of the rule, else a small job's (these are one sparse
    LU per layer, or a few tensors)."""
    return int(P["resources"].get(rule, {}).get(key, {"mem_mb": 2000, "runtime": 20}[key]))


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


def direct_inputs(wildcards):
    """The direct-tensor aggregates of the (prep, alpha) that have a static layer."""
    return [f"{RES}/elastic_direct_aggregate/{p}/alpha{a}.nc" for p, a in static_pairs()]


def collect_options_direct(input):
    """collect_options, with the direct-tensor aggregates passed among the fits (incline
    collect recognises them by their `kind` attribute)."""
    opts = collect_options(input)
    extra = list(input.direct) if "direct" in input.keys() else []
    if extra:
        fits = list(input.fits) if "fits" in input.keys() else []
        # a repeated --fits replaces the first: this one lists every file
        opts += " " + " ".join(["--fits"] + fits + extra)
    return opts
