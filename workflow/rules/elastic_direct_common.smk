# Helpers of the direct elastic tensor's rules (workflow/rules/elastic_direct.smk): its
# config, its resources and the summary's extra inputs.

ED = P["elastic_direct"]


def direct_resource(rule, key):
    """The config's resources entry of the rule, else a small job's (these are one sparse
    LU per layer, or a few tensors)."""
    return int(P["resources"].get(rule, {}).get(key, {"mem_mb": 2000, "runtime": 20}[key]))


def direct_inputs(wildcards):
    """The direct-tensor aggregates of the (prep, alpha) that have a static layer."""
    return [f"{RES}/elastic_direct_aggregate/{p}/alpha{a}.nc" for p, a in static_pairs()]


def collect_options_direct(input):
    """collect_options, with the direct-tensor aggregates passed among the fits (incline
    collect recognises them by their `kind` attribute)."""
    merged = {k: input[k] for k in input.keys()}
    extra = list(merged.pop("direct", []))
    if extra:
        merged["fits"] = list(merged.get("fits", [])) + extra
    return collect_options(merged)
