# Configuration, design table, path scheme and helpers shared by every rule. The choices
# themselves (angles, load batches, which layers get a fit, which layer each figure draws)
# are plain functions of incline.workflow.design, tested in tests/test_workflow_design.py;
# this file binds them to the config and the outcomes checkpoint.
#
# The config is validated twice against workflow/schemas/config.schema.yaml: as written
# (types, ranges, unknown keys; no defaults, so that a top-level key means "the user set
# it"), then as resolved for the chosen scale, which fills in the schema's defaults.
import os
import sys
from pathlib import Path

from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from incline.workflow import design, settings
from incline.workflow import resources as _resources
from incline.workflow.design import afmt, collect_options
from incline.workflow.settings import cli_options, source_hash

# Jobs run the `incline` command of the Python environment that runs Snakemake, and keep
# BLAS single-threaded (every job is one thread; threaded BLAS on the small dense products
# of an oversubscribed machine is much slower: docs/response.md, "Speed").
shell.prefix(
    f'set -euo pipefail; export PATH="{Path(sys.executable).parent}:$PATH"'
    '; export OPENBLAS_NUM_THREADS="${{OPENBLAS_NUM_THREADS:-1}}"'
    ' OMP_NUM_THREADS="${{OMP_NUM_THREADS:-1}}"; '
)




for _key in list(config):
    if isinstance(config[_key], (dict, list)):
        config[_key] = settings.typed(config[_key])

try:
    settings.check_finite(config, "")
    for _name in [config.get("scale"), *config.get("scales", {})]:
        settings.check_scale_name(_name)
except ValueError as exc:
    raise WorkflowError(f"config: {exc}") from None

validate(config, "../schemas/config.schema.yaml", set_default=False)

SCALE = config["scale"]
if SCALE not in config["scales"]:
    raise WorkflowError(
        f"config: unknown scale {SCALE!r}; choose one of {sorted(config['scales'])}"
    )


_top = {k: v for k, v in config.items() if k not in ("scale", "scales")}
try:
    _scale = settings.angles_choice(config["scales"][SCALE], _top, f"scales.{SCALE}")
except ValueError as exc:
    raise WorkflowError(f"config: {exc}") from None
P = settings.merge(_scale, _top)
_resolved = {"scale": SCALE, "scales": {SCALE: P}}
validate(_resolved, "../schemas/config.schema.yaml")
P = _resolved["scales"][SCALE]
P["prepare_options"] = settings.yaml_words(P["prepare_options"])


PREPS = list(P["preps"])
SEEDS = [str(s) for s in P["seeds"]]
SCAN = P["alpha_c"]
for _key in ("n_grains", "aspect", "max_time"):  # the scan's layers: the study's by default
    if SCAN[_key] is None:
        SCAN[_key] = P[_key]
SCAN_PREPS = list(SCAN["preps"])
SCAN_SEEDS = [str(s) for s in SCAN["seeds"]]
# The study's angles: absolute (ALPHAS) or fractions of each preparation's alpha_c
# (FRACTIONS; the angles then come from the scan's checkpoints, study_alphas()).
try:
    SCAN_ALPHAS = design.alphas_by_prep(SCAN["alphas"], SCAN_PREPS)
    FRACTIONS = None
    if P["alpha_fractions"] is not None:
        FRACTIONS = design.check_fractions(P["alpha_fractions"], PREPS)
        _unscanned = [p for p in PREPS if p not in SCAN_PREPS]
        if _unscanned:
            raise ValueError(f"alpha_fractions: preparation(s) {_unscanned} are not in "
                             f"alpha_c.preps {SCAN_PREPS}, so they have no alpha_c")
        ALPHAS = None
    else:
        ALPHAS = design.alphas_by_prep(P["alphas"], PREPS)
except ValueError as exc:
    raise WorkflowError(f"config: {exc}") from None
N_LOADS = int(P["n_loads"])
BATCH_SIZE, BATCHES = design.load_batches(N_LOADS, P["load_batch"])


def _check_layer_size(preps, n_grains, aspect, max_time, what):
    """The preparation's own checks, for every preparation, before any job runs."""
    try:
        for prep in preps:
            settings.check_prepare_options(P, prep, n_grains, aspect, max_time)
    except ValueError as exc:
        raise WorkflowError(f"config: {what}{exc}") from None


_check_layer_size(PREPS, P["n_grains"], P["aspect"], P["max_time"], "")
_check_layer_size(SCAN_PREPS, SCAN["n_grains"], SCAN["aspect"], SCAN["max_time"], "alpha_c: ")
try:
    settings.check_command_options("fit", P["fit_options"])
except ValueError as exc:
    raise WorkflowError(f"config: {exc}") from None

RES = f"results/{SCALE}"
LOGS = f"logs/{SCALE}"
BENCH = f"results/{SCALE}/benchmarks"
FIGDIR = f"{RES}/figures"


wildcard_constraints:
    prep="|".join(["GG", "RL", "AV"]),
    alpha=r"\d+(\.\d+)?",
    seed=r"\d+",
    batch=r"\d+",
    round=r"\d+",


# Resources (mem_mb in MB, runtime in minutes) at the chosen scale, per rule. Its cost
# model, fitted to the rules' benchmarks (workflow/resources.yaml, written by
# `incline resources`; docs/cluster.md), evaluated at the scale's largest job (N, max_time,
# loads x thetas per job, files read), times the safety margins recorded in that file. An
# entry `resources: {rule: {mem_mb, runtime}}` of the scale or of the top level wins, and
# Snakemake's --set-resources wins over both. The SLURM executor asks for
# --cpus-per-task = threads (no rule sets cpus_per_task), --mem = mem_mb, --time = runtime.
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


def prepare_options(n_grains, aspect, max_time):
    return settings.prepare_options(P, n_grains, aspect, max_time)


# AV layers of one seed and settings share their flow stage (computed once, every layer the
# same bit for bit as computed alone: incline.prepare.flow_store) through this directory.
AV_FLOWS = f"{RES}/av_flows"


def av_flow_store(wildcards):
    """``--av-flow-store`` for an AV layer's command, nothing for GG and RL."""
    return f"--av-flow-store {AV_FLOWS}" if wildcards.prep == "AV" else ""


_OUTCOMES = {}


def outcomes():
    """{(prep, alpha, seed): outcome} of the layers (waits for the outcomes checkpoint)."""
    path = checkpoints.outcomes.get().output.outcomes
    key = (path, os.path.getmtime(path))
    if key not in _OUTCOMES:
        import xarray as xr

        with xr.open_dataset(path) as ds:
            _OUTCOMES[key] = design.outcome_table(ds)
    return _OUTCOMES[key]


_SCAN_STATES = {}


def scan_state(prep, last=None):
    """(path, state) of round ``last`` of ``prep``'s alpha_c scan (incline alpha-c-round),
    or, ``last`` None, of its final round, the first that proposes no angles (waits for
    the scan's checkpoints, one per round)."""
    return round_state(checkpoints.alpha_c_round, last, prep=prep)


def round_state(checkpoint, last=None, **wildcards):
    """scan_state for the scan whose rounds are ``checkpoint`` with ``wildcards`` (the
    alpha_c scan's, or the alpha_c study's per variant)."""
    import json

    k = 0
    while True:
        path = checkpoint.get(round=str(k), **wildcards).output.state
        key = (path, os.path.getmtime(path))
        if key not in _SCAN_STATES:
            with open(path) as fh:
                _SCAN_STATES[key] = json.load(fh)
        state = _SCAN_STATES[key]
        if k == last or (last is None and not state["next"]):
            return path, state
        k += 1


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


def named(input, name, flag=""):
    """The named input ``name`` as words for a shell command, after ``flag`` if given. While
    a checkpoint it waits for has not run (a dry run), the input is that checkpoint's
    output, unnamed: then the files as they are (no flag), so that the command still parses."""
    if name not in input.keys():
        return "" if flag else " ".join(input)
    value = input[name]
    words = value if isinstance(value, str) else " ".join(value)
    return f"{flag} {words}" if flag else words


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


_SKIPPED = set()


def study_alphas():
    """{prep: [alpha wildcard, ...]}: the config's ``alphas``, or its ``alpha_fractions`` of
    each preparation's alpha_c (waits for the scan). A preparation whose scan found no
    alpha_c gets no angles, said once on stderr."""
    if FRACTIONS is None:
        return ALPHAS
    out = {}
    for prep in PREPS:
        state = scan_state(prep)[1]
        out[prep] = design.alphas_from_fractions(state["alpha_c"], FRACTIONS[prep], P["alpha_grid"])
        if not out[prep] and prep not in _SKIPPED:
            _SKIPPED.add(prep)
            print(f"incline: {prep} has no alpha_c (scan status {state['status']}): its study "
                  "layers are skipped", file=sys.stderr)
    if not any(out.values()):
        raise WorkflowError(
            "alpha_fractions: no preparation has an alpha_c (no static layer in any scan, "
            f"results in {RES}/alpha_c/rounds): there is nothing to study"
        )
    return out


def layer_paths(pairs=None):
    alphas = study_alphas()
    return [
        f"{RES}/layers/{p}/alpha{a}/seed{s}.nc"
        for p in PREPS
        for a in alphas[p]
        for s in SEEDS
        if pairs is None or (p, a) in pairs
    ]


def static_seeds(prep, alpha):
    """Seeds of (prep, alpha) whose layer ended static (waits for the layers)."""
    return design.static_seeds(outcomes(), SEEDS, prep, alpha)


def static_pairs():
    """(prep, alpha) that get profiles and a fit (waits for the layers)."""
    return design.static_pairs(outcomes(), PREPS, study_alphas(), SEEDS)


def snapshot_layer():
    """(prep, alpha, seed) of figure 1's layer, or None (waits for the layers)."""
    return design.snapshot_layer(outcomes(), PREPS, study_alphas(), SEEDS)


def sliding_layer():
    """(prep, alpha, seed) of figure 6d's layer, or None (waits for the layers)."""
    return design.sliding_layer(outcomes(), PREPS, study_alphas(), SEEDS)


FIGURES = [
    "fig1_layer",
    "fig2_profiles",
    "fig3_fitting",
    "fig4_moduli",
    "fig5_micro",
    "fig6_mobilisation",
]
TABLES = ["table1.csv", "table1.md", "table1.tex", "findings.md"]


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


def figure_outputs(name, category):
    png = report(f"{FIGDIR}/{name}.png", caption=f"../report/{name}.rst", category=category)
    return [png, f"{FIGDIR}/{name}.pdf"]
