# The unjamming angle, one adaptive scan per preparation, in rounds: each round prepares
# layers at a few angles with every seed of the scan, then a checkpoint (alpha_c_round)
# adds their outcomes to the round before's and chooses the next round's angles (widen the
# bracket, then bisect the crossing of the static fraction through 1/2;
# incline.prepare.alpha_c.next_angles). The first round that proposes no angles ends the
# scan; alpha_c reads all its layers. The layers have the study's N, aspect and max_time
# unless alpha_c sets them.


def scan_round_inputs(wildcards):
    """Round ``round``'s layers (round 0: the bracket, else the angles the round before
    proposed) and the state after the round before."""
    k = int(wildcards.round)
    out = {}
    if k == 0:
        angles = SCAN_ALPHAS[wildcards.prep]
    else:
        out["previous"], state = scan_state(wildcards.prep, last=k - 1)
        angles = [afmt(a) for a in state["next"]]
    out["layers"] = [
        f"{RES}/alpha_c/layers/{wildcards.prep}/alpha{a}/seed{s}.nc"
        for a in angles
        for s in SCAN_SEEDS
    ]
    return out


def named(input, name):
    """The named input ``name`` as words for a shell command ("" while a checkpoint it
    waits for has not run, as in a dry run)."""
    if name not in input.keys():
        return ""
    value = input[name]
    return value if isinstance(value, str) else " ".join(value)


def scan_inputs(wildcards):
    """Every layer of the scan of ``prep`` and its final state (waits for the rounds)."""
    path, state = scan_state(wildcards.prep)
    return {
        "state": path,
        "layers": [
            f"{RES}/alpha_c/layers/{wildcards.prep}/alpha{a}/seed{s}.nc"
            for a in state["counts"]
            for s in SCAN_SEEDS
        ],
    }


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
        previous=lambda wildcards, input: (
            f"--previous {input.previous}" if "previous" in input.keys() else ""
        ),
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
        state=lambda wildcards, input: named(input, "state"),
    shell:
        "incline alpha-c {params.layers} --state {params.state} --out {output.alpha_c} > {log} 2>&1"
