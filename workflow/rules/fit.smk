# The orthotropic elastic fit of each (prep, alpha) that has at least one static layer.


rule fit:
    input:
        profiles=rules.profiles.output.profiles,
    output:
        fit=f"{RES}/fit/{{prep}}/alpha{{alpha}}.nc",
    log:
        f"{LOGS}/fit/{{prep}}/alpha{{alpha}}.log",
    benchmark:
        f"{BENCH}/fit/{{prep}}/alpha{{alpha}}.tsv"
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=resource("fit", "mem_mb"),
        runtime=resource("fit", "runtime"),
    params:
        options=cli_options(P["fit_options"]),
    shell:
        "NUMBA_NUM_THREADS={threads} incline fit {input.profiles} {params.options}"
        " --out {output.fit} > {log} 2>&1"
