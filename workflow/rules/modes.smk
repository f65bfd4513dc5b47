# Vibration modes of each static layer (issue 18, docs/modes.md), then aggregated over the
# static seeds of a (prep, alpha). Flowing layers have none (the outcomes checkpoint).
import math

# mem_mb and runtime (minutes) of the two rules: the config's `resources` entry, else an
# estimate from the scale's N and solver (docs/modes.md, "Speed and memory": dense eigh of
# both contact rules ~ 30 s at 3N = 2700 dofs, cubic in 3N, memory 3 (3N)^2 doubles;
# shift-invert of the k lowest modes ~ linear in 3N), with a safety factor of 3 on time.
_MODES_NDOF = 3 * int(P["n_grains"])
_MODES_FULL = P["modes"]["method"] == "full"
_MODES_SECONDS = (
    30.0 * (_MODES_NDOF / 2700) ** 3 if _MODES_FULL else 20.0 * max(1.0, _MODES_NDOF / 10800)
)
MODES_RESOURCES = {
    _name: {
        "mem_mb": int(
            P["resources"].get(_name, {}).get("mem_mb", 500 + (24 * _MODES_NDOF**2 / 1e6 if
                                                                _MODES_FULL and _name == "modes" else 0))
        ),
        "runtime": int(
            P["resources"].get(_name, {}).get(
                "runtime", max(1, math.ceil(3 * _MODES_SECONDS / 60)) if _name == "modes" else 1
            )
        ),
    }
    for _name in ("modes", "modes_aggregate")
}


rule modes:
    input:
        layer=rules.prepare.output.layer,
    output:
        modes=f"{RES}/modes/{{prep}}/alpha{{alpha}}/seed{{seed}}.nc",
    log:
        f"{LOGS}/modes/{{prep}}/alpha{{alpha}}/seed{{seed}}.log",
    benchmark:
        f"{BENCH}/modes/{{prep}}/alpha{{alpha}}/seed{{seed}}.tsv"
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=MODES_RESOURCES["modes"]["mem_mb"],
        runtime=MODES_RESOURCES["modes"]["runtime"],
    params:
        method=P["modes"]["method"],
        k=P["modes"]["k"],
        epsilon=P["micro_epsilon"],
    shell:
        "incline modes {input.layer} --method {params.method} --k {params.k}"
        " --epsilon {params.epsilon} --out {output.modes} > {log} 2>&1"


rule modes_aggregate:
    input:
        modes=lambda wildcards: expand(
            f"{RES}/modes/{wildcards.prep}/alpha{wildcards.alpha}/seed{{seed}}.nc",
            seed=static_seeds(wildcards.prep, wildcards.alpha),
        ),
    output:
        aggregate=f"{RES}/modes_aggregate/{{prep}}/alpha{{alpha}}.nc",
    log:
        f"{LOGS}/modes_aggregate/{{prep}}/alpha{{alpha}}.log",
    benchmark:
        f"{BENCH}/modes_aggregate/{{prep}}/alpha{{alpha}}.tsv"
    conda:
        "../envs/incline.yaml"
    threads: 1
    resources:
        mem_mb=MODES_RESOURCES["modes_aggregate"]["mem_mb"],
        runtime=MODES_RESOURCES["modes_aggregate"]["runtime"],
    shell:
        "incline modes-aggregate {input.modes} --out {output.aggregate} > {log} 2>&1"
