# Helpers of the alpha_c study's rules (workflow/rules/alpha_c_study.smk): its config read
# into each variant's options, its resources and its input functions.
import math

from incline.alpha_c_study import resolve as _resolve_study

try:
    STUDY_VARIANTS = _resolve_study(P)
except ValueError as exc:
    raise WorkflowError(f"config: {exc}") from None
STUDY = P["alpha_c_study"]
STUDY_SEEDS = [str(s) for s in STUDY["seeds"]]
ACS = f"{RES}/alpha_c_study"


wildcard_constraints:
    variant=r"[A-Za-z0-9][A-Za-z0-9_-]*",


def _study_layer_resources():
    """{(variant, prep): {mem_mb, runtime}} of the study's layers: prepare_scan's cost model
    (workflow/resources.yaml) at the variant's N and max_time, the runtime times the number
    of steps against the model's (the time step follows the contact time, which scales as
    kn^-1/2); the config's `resources: {prepare_scan: ...}` wins."""
    from incline.parameters import PARAMETERS

    out = {}
    for v, spec in STUDY_VARIANTS.items():
        o = spec["options"]
        Pv = settings.merge(P, {"alpha_c": {"preps": spec["preps"], "n_grains": o["n_grains"],
                                            "max_time": o["max_time"]}})
        derived = _resources.predict(_resources.load(RESOURCE_MODELS), Pv)["prepare_scan"]
        steps = (o.get("kn", P["kn"]) / PARAMETERS["kn"].default) ** 0.5 * (
            PARAMETERS["dt_over_tc"].default / o.get("dt_over_tc", PARAMETERS["dt_over_tc"].default))
        for prep in spec["preps"]:
            r = {"mem_mb": int(derived[prep]["mem_mb"]),
                 "runtime": int(math.ceil(derived[prep]["runtime"] * max(1.0, steps)))}
            r.update({k: int(x) for k, x in P["resources"].get("prepare_scan", {}).items()})
            out[v, prep] = r
    return out


STUDY_RESOURCES = _study_layer_resources()


def study_resource(key):
    return lambda wildcards: STUDY_RESOURCES[wildcards.variant, wildcards.prep][key]


def study_layers(wildcards, angles):
    return [
        f"{ACS}/layers/{wildcards.variant}/{wildcards.prep}/alpha{a}/seed{s}.nc"
        for a in angles
        for s in STUDY_SEEDS
    ]


def study_state(wildcards, last=None):
    return round_state(checkpoints.study_round, last, variant=wildcards.variant,
                       prep=wildcards.prep)


def study_round_inputs(wildcards):
    """Round ``round`` of the scan of (variant, prep): round 0 the variant's bracket, else
    the angles the round before proposed, and the state after the round before."""
    k = int(wildcards.round)
    if k == 0:
        return {"layers": study_layers(wildcards, STUDY_VARIANTS[wildcards.variant]["alphas"][wildcards.prep])}
    previous, state = study_state(wildcards, last=k - 1)
    return {"previous": previous, "layers": study_layers(wildcards, [afmt(a) for a in state["next"]])}


def study_scan_inputs(wildcards):
    """Every layer of the scan of (variant, prep) and its final state (waits for the rounds)."""
    path, state = study_state(wildcards)
    return {"state": path, "layers": study_layers(wildcards, list(state["counts"]))}


def study_scans(wildcards):
    if not STUDY_VARIANTS:
        raise WorkflowError("config: alpha_c_study defines no variant to run (alpha_c_study."
                            "variants, alpha_c_study.run); the scale alpha_c has the study's")
    return [f"{ACS}/scans/{v}/{p}.nc" for v, spec in STUDY_VARIANTS.items() for p in spec["preps"]]
