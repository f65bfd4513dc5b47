# Configuration, design table, path scheme and helpers shared by every rule.
#
# The config is validated twice against workflow/schemas/config.schema.yaml: as written
# (types, ranges, unknown keys; no defaults, so that a top-level key means "the user set
# it"), then as resolved for the chosen scale, which fills in the schema's defaults.
import copy
import math
import os
import sys
from pathlib import Path

from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

# Jobs run the `incline` command of the Python environment that runs Snakemake, and keep
# BLAS single-threaded (every job is one thread; threaded BLAS on small dense products of an
# oversubscribed machine was measured 10-100x slower, docs/response.md).
shell.prefix(
    f'set -euo pipefail; export PATH="{Path(sys.executable).parent}:$PATH"'
    '; export OPENBLAS_NUM_THREADS="${{OPENBLAS_NUM_THREADS:-1}}"'
    ' OMP_NUM_THREADS="${{OMP_NUM_THREADS:-1}}"; '
)




def _typed(value):
    """Numbers and booleans inside lists and mappings given with --config arrive as strings
    (Snakemake reads them with YAML's BaseLoader): read them back as YAML scalars."""
    if isinstance(value, dict):
        return {k: _typed(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_typed(v) for v in value]
    if isinstance(value, str):
        import yaml

        try:
            parsed = yaml.safe_load(value)
        except yaml.YAMLError:
            return value
        return parsed if isinstance(parsed, (bool, int, float)) else value
    return value


for _key in list(config):
    if isinstance(config[_key], (dict, list)):
        config[_key] = _typed(config[_key])

validate(config, "../schemas/config.schema.yaml", set_default=False)

SCALE = config["scale"]
if SCALE not in config["scales"]:
    raise WorkflowError(
        f"config: unknown scale {SCALE!r}; choose one of {sorted(config['scales'])}"
    )


def _merge(base, over):
    """``over`` on top of ``base``; mappings merged key by key, anything else replaced."""
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


P = _merge(
    config["scales"][SCALE],
    {k: v for k, v in config.items() if k not in ("scale", "scales")},
)
_resolved = {"scale": SCALE, "scales": {SCALE: P}}
validate(_resolved, "../schemas/config.schema.yaml")
P = _resolved["scales"][SCALE]


def afmt(a):
    """The alpha wildcard of an angle: 0, 15, 20.5, 17.25."""
    return f"{float(a):g}"


PREPS = list(P["preps"])
if isinstance(P["alphas"], dict):
    _lacking = [p for p in PREPS if p not in P["alphas"]]
    if _lacking:
        raise WorkflowError(
            f"config: alphas is a mapping but gives no angles for preparation(s) {_lacking}"
        )
    ALPHAS = {p: [afmt(a) for a in P["alphas"][p]] for p in PREPS}
else:
    ALPHAS = {p: [afmt(a) for a in P["alphas"]] for p in PREPS}
SEEDS = [str(s) for s in P["seeds"]]
SCAN = P["alpha_c"]
SCAN_PREPS = list(SCAN["preps"])
SCAN_ALPHAS = [afmt(a) for a in SCAN["alphas"]]
SCAN_SEEDS = [str(s) for s in SCAN["seeds"]]
N_LOADS = int(P["n_loads"])
BATCH_SIZE = int(P["load_batch"] or N_LOADS)
BATCHES = [str(b) for b in range(math.ceil(N_LOADS / BATCH_SIZE))]


def _check_layer_size(n_grains, aspect, what):
    """The preparation's own checks (N too small for the layer, unknown or out-of-range
    prepare_options), before any job runs."""
    from incline.prepare.protocols import PrepareConfig

    extra = dict(P["prepare_options"])
    fields = set(PrepareConfig.__dataclass_fields__) - {"prep", "alpha", "seed", "n_grains"}
    unknown = sorted(set(extra) - fields)
    if unknown:
        raise WorkflowError(
            f"config: prepare_options: unknown option(s) {unknown}; "
            f"`incline prepare --help` lists them: {sorted(fields)}"
        )
    extra.update(aspect=float(aspect), mu=float(P["mu"]), kn=float(P["kn"]))
    try:
        PrepareConfig(prep=PREPS[0], alpha=0.0, n_grains=int(n_grains), **extra).validate()
    except (TypeError, ValueError) as exc:
        raise WorkflowError(f"config: {what}{exc}") from None


_check_layer_size(P["n_grains"], P["aspect"], "")
_check_layer_size(SCAN["n_grains"], SCAN["aspect"], "alpha_c: ")

RES = f"results/{SCALE}"
LOGS = f"logs/{SCALE}"
BENCH = f"results/{SCALE}/benchmarks"
FIGDIR = f"{RES}/figures"


wildcard_constraints:
    prep="|".join(["GG", "RL", "AV"]),
    alpha=r"\d+(\.\d+)?",
    seed=r"\d+",
    batch=r"\d+",


# Resources (mem_mb in MB, runtime in minutes) at the chosen scale, per rule. Its cost
# model, fitted to the rules' benchmarks (workflow/resources.yaml, written by
# `incline resources`; docs/cluster.md), evaluated at the scale's largest job (N, max_time,
# loads x thetas per job, files read), times the safety margins recorded in that file. An
# entry `resources: {rule: {mem_mb, runtime}}` of the scale or of the top level wins, and
# Snakemake's --set-resources wins over both. The SLURM executor asks for
# --cpus-per-task = threads (no rule sets cpus_per_task), --mem = mem_mb, --time = runtime.
from incline import resources as _resources

RESOURCE_MODELS = Path(workflow.basedir) / "workflow" / "resources.yaml"
DERIVED_RESOURCES = _resources.predict(_resources.load(RESOURCE_MODELS), P)


def resource(rule, key):
    """The rule's ``key`` (mem_mb or runtime): the config's entry, else the derived value (for
    prepare and prepare_scan a function of the preparation)."""
    given = P["resources"].get(rule, {})
    if key in given:
        return int(given[key])
    derived = DERIVED_RESOURCES[rule]
    if key not in derived:  # per preparation
        return lambda wildcards: int(derived[wildcards.prep][key])
    return int(derived[key])


def source_hash(*modules):
    """SHA-256 of the source files of some incline modules: a param of the cheap rules that
    draw or collect, so that editing their code reruns them (expensive rules are rerun on
    purpose, with --forcerun)."""
    import hashlib
    import importlib.util

    digest = hashlib.sha256()
    for name in modules:
        spec = importlib.util.find_spec(name)
        origin = Path(spec.origin)
        files = sorted(origin.parent.glob("*.py")) if origin.name == "__init__.py" else [origin]
        for f in files:
            digest.update(f.read_bytes())
    return digest.hexdigest()[:16]


def cli_options(options):
    """A mapping name -> value as command-line options ``--name value`` (lists spread)."""
    out = []
    for name, value in sorted(options.items()):
        flag = "--{}".format(str(name).replace("_", "-"))
        if value is True:
            out.append(flag)
        elif value is False or value is None:
            continue
        elif isinstance(value, (list, tuple)):
            spread = " ".join(str(v) for v in value)
            out.append(f"{flag} {spread}")
        else:
            out.append(f"{flag} {value}")
    return " ".join(out)


def prepare_options(n_grains, aspect, max_time):
    opts = dict(P["prepare_options"])
    opts.update(n_grains=n_grains, aspect=aspect, mu=P["mu"], kn=P["kn"], max_time=max_time)
    return cli_options(opts)


_OUTCOMES = {}


def outcomes():
    """{(prep, alpha, seed): outcome} of the layers (waits for the outcomes checkpoint)."""
    path = checkpoints.outcomes.get().output.outcomes
    key = (path, os.path.getmtime(path))
    if key not in _OUTCOMES:
        import xarray as xr

        with xr.open_dataset(path) as ds:
            _OUTCOMES[key] = {
                (str(p), afmt(a), str(int(s))): str(o)
                for p, a, s, o in zip(
                    ds["layer_prep"].values,
                    ds["layer_alpha"].values,
                    ds["layer_seed"].values,
                    ds["layer_outcome"].values,
                )
            }
    return _OUTCOMES[key]


def layer_paths(pairs=None):
    return [
        f"{RES}/layers/{p}/alpha{a}/seed{s}.nc"
        for p in PREPS
        for a in ALPHAS[p]
        for s in SEEDS
        if pairs is None or (p, a) in pairs
    ]


def static_seeds(prep, alpha):
    """Seeds of (prep, alpha) whose layer ended static (waits for the layers)."""
    table = outcomes()
    return [s for s in SEEDS if table.get((prep, alpha, s)) == "static"]


def static_pairs():
    """(prep, alpha) with at least one static layer: those get profiles and a fit;
    the others are recorded as missing in the summary."""
    return [(p, a) for p in PREPS for a in ALPHAS[p] if static_seeds(p, a)]


def sliding_layer():
    """The AV layer nearest alpha_c (the largest static alpha; else any preparation's)."""
    for prep in sorted(PREPS, key=lambda p: p != "AV"):
        for a in sorted(ALPHAS[prep], key=float, reverse=True):
            seeds = static_seeds(prep, a)
            if seeds:
                return prep, a, seeds[0]
    return None


def snapshot_layer():
    """The layer of figure 1: GG (else the first preparation) at its smallest static alpha."""
    for prep in sorted(PREPS, key=lambda p: p != "GG"):
        for a in sorted(ALPHAS[prep], key=float):
            seeds = static_seeds(prep, a)
            if seeds:
                return prep, a, seeds[0]
    return None


FIGURES = [
    "fig1_layer",
    "fig2_profiles",
    "fig3_fitting",
    "fig4_moduli",
    "fig5_micro",
    "fig6_mobilisation",
]
TABLES = ["table1.csv", "table1.md", "table1.tex"]


def final_targets():
    targets = [f"{RES}/summary.nc"]
    targets.extend(f"{FIGDIR}/{f}.{ext}" for f in FIGURES for ext in ("png", "pdf"))
    targets.extend(f"{FIGDIR}/{t}" for t in TABLES)
    return targets


def collect_inputs(wildcards):
    """The inputs that depend on the layers' outcomes."""
    pairs = static_pairs()
    snap = snapshot_layer()
    slide = sliding_layer()
    out = {
        "profiles": [f"{RES}/profiles/{p}/alpha{a}.nc" for p, a in pairs],
        "fits": [f"{RES}/fit/{p}/alpha{a}.nc" for p, a in pairs],
    }
    for name, pick in (("snapshot", snap), ("sliding", slide)):
        if pick is not None:
            p, a, s = pick
            out[f"{name}_layer"] = f"{RES}/layers/{p}/alpha{a}/seed{s}.nc"
            out[f"{name}_micro"] = f"{RES}/micro/{p}/alpha{a}/seed{s}.nc"
    return out


def collect_options(input):
    """The options of `incline collect` that depend on the layers' outcomes."""
    keys = set(input.keys())
    opts = []
    for name in ("profiles", "fits"):
        if name in keys:
            opts.append(" ".join([f"--{name}"] + list(input[name])))
    for name in ("snapshot", "sliding"):
        if f"{name}_layer" in keys:
            layer, micro = input[f"{name}_layer"], input[f"{name}_micro"]
            opts.append(f"--{name} {layer} {micro}")
    return " ".join(opts)


def figure_outputs(name, category):
    png = report(f"{FIGDIR}/{name}.png", caption=f"../report/{name}.rst", category=category)
    return [png, f"{FIGDIR}/{name}.pdf"]
