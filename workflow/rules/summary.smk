# The fan-in: every dataset of the study into results/<scale>/summary.nc, then the paper's
# figures and table from that file alone.


rule collect:
    input:
        unpack(collect_inputs),
        outcomes=rules.outcomes.output.outcomes,
        micro=lambda wildcards: [
            f"{RES}/micro_aggregate/{p}/alpha{a}.nc" for p, al in study_alphas().items() for a in al
        ],
        alpha_c=expand(f"{RES}/alpha_c/{{prep}}.nc", prep=SCAN_PREPS),
        direct=direct_inputs,
        modes=lambda wildcards: [
            f"{RES}/modes_aggregate/{p}/alpha{a}.nc" for p, a in static_pairs()
        ],
    output:
        summary=f"{RES}/summary.nc",
    log:
        f"{LOGS}/collect.log",
    benchmark:
        f"{BENCH}/collect.tsv"
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=resource("collect", "mem_mb"),
        runtime=resource("collect", "runtime"),
    params:
        scale=SCALE,
        design=lambda wildcards, input: collect_options_direct(input),
        preps=" ".join(PREPS),
        thetas=" ".join(str(t) for t in P["thetas"]),
        code=source_hash("incline.collect", "incline.workflow.cli"),
    shell:
        "incline collect --scale {params.scale} --preps {params.preps}"
        " --outcomes {input.outcomes}"
        " --micro {input.micro} --alpha-c {input.alpha_c} --modes {input.modes}"
        " {params.design}"
        " --out {output.summary} > {log} 2>&1"


rule figures:
    input:
        summary=rules.collect.output.summary,
    output:
        *figure_outputs("fig1_layer", "1. Layers"),
        *figure_outputs("fig2_profiles", "2. Stress response"),
        *figure_outputs("fig3_fitting", "3. Elastic fit"),
        *figure_outputs("fig4_moduli", "3. Elastic fit"),
        *figure_outputs("fig5_micro", "4. Contact network"),
        *figure_outputs("fig6_mobilisation", "4. Contact network"),
        *figure_outputs("fig7_modes", "6. Vibration modes"),
    log:
        f"{LOGS}/figures.log",
    benchmark:
        f"{BENCH}/figures.tsv"
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=resource("figures", "mem_mb"),
        runtime=resource("figures", "runtime"),
    params:
        outdir=lambda wildcards, output: os.path.dirname(output[0]),
        dpi=P["figures"]["dpi"],
        code=source_hash("incline.figures"),
    shell:
        "incline figures {input.summary} --outdir {params.outdir} --dpi {params.dpi}"
        " > {log} 2>&1"


rule table1:
    input:
        summary=rules.collect.output.summary,
    output:
        csv=report(f"{FIGDIR}/table1.csv", caption="../report/table1.rst", category="5. Table 1"),
        md=f"{FIGDIR}/table1.md",
        tex=f"{FIGDIR}/table1.tex",
        findings=f"{FIGDIR}/findings.md",
    log:
        f"{LOGS}/table1.log",
    benchmark:
        f"{BENCH}/table1.tsv"
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=resource("table1", "mem_mb"),
        runtime=resource("table1", "runtime"),
    params:
        outdir=lambda wildcards, output: os.path.dirname(output[0]),
        code=source_hash("incline.figures"),
    shell:
        "incline table {input.summary} --outdir {params.outdir} > {log} 2>&1"
