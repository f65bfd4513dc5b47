"""The study's design as the workflow draws it: which angles each preparation gets, how the
load points are split into jobs, and, once the layers are prepared, which (prep, alpha) get
profiles and a fit and which layers the figures draw (figure 1, figure 6d).

Plain functions of the resolved config and of the layers' outcomes; workflow/rules/common.smk
calls them. ``alpha`` values are handled as the workflow's wildcards, strings written by
:func:`afmt`; seeds as strings.
"""
from __future__ import annotations

import math


def afmt(a) -> str:
    """The alpha wildcard of an angle (degrees): 0, 15, 20.5, 17.25."""
    return f"{float(a):g}"


def alphas_by_prep(alphas, preps) -> dict[str, list[str]]:
    """{prep: [alpha wildcard, ...]} from the config's ``alphas``: one list for every
    preparation, or a mapping prep -> list that must name every preparation."""
    preps = list(preps)
    if isinstance(alphas, dict):
        lacking = [p for p in preps if p not in alphas]
        if lacking:
            raise ValueError(
                f"alphas is a mapping but gives no angles for preparation(s) {lacking}"
            )
        return {p: [afmt(a) for a in alphas[p]] for p in preps}
    return {p: [afmt(a) for a in alphas] for p in preps}


def load_batches(n_loads: int, load_batch) -> tuple[int, list[str]]:
    """(load points per response job, [batch wildcard, ...]): ``load_batch`` points per job
    (all ``n_loads`` in one job when it is 0 or None), the last batch possibly shorter."""
    size = int(load_batch or n_loads)
    return size, [str(b) for b in range(math.ceil(int(n_loads) / size))]


def outcome_table(ds) -> dict[tuple[str, str, str], str]:
    """{(prep, alpha wildcard, seed): outcome} of an outcomes dataset (``incline outcomes``)."""
    return {
        (str(p), afmt(a), str(int(s))): str(o)
        for p, a, s, o in zip(
            ds["layer_prep"].values,
            ds["layer_alpha"].values,
            ds["layer_seed"].values,
            ds["layer_outcome"].values,
        )
    }


def static_seeds(table, seeds, prep, alpha) -> list[str]:
    """Seeds of (prep, alpha), in the config's order, whose layer ended static."""
    return [s for s in seeds if table.get((prep, alpha, s)) == "static"]


def static_pairs(table, preps, alphas, seeds) -> list[tuple[str, str]]:
    """(prep, alpha) with at least one static layer: those get profiles and a fit; the others
    are recorded as missing in the summary. ``alphas`` is :func:`alphas_by_prep`'s mapping."""
    return [(p, a) for p in preps for a in alphas[p] if static_seeds(table, seeds, p, a)]


def snapshot_layer(table, preps, alphas, seeds):
    """(prep, alpha, seed) of the layer of figure 1: GG (else the first preparation that has
    one) at its smallest alpha with a static layer, that alpha's first static seed; None when
    no layer is static."""
    for prep in sorted(preps, key=lambda p: p != "GG"):
        for a in sorted(alphas[prep], key=float):
            found = static_seeds(table, seeds, prep, a)
            if found:
                return prep, a, found[0]
    return None


def sliding_layer(table, preps, alphas, seeds):
    """(prep, alpha, seed) of the layer of figure 6d, the one nearest alpha_c: AV (else the
    first preparation that has one) at its largest alpha with a static layer, that alpha's
    first static seed; None when no layer is static."""
    for prep in sorted(preps, key=lambda p: p != "AV"):
        for a in sorted(alphas[prep], key=float, reverse=True):
            found = static_seeds(table, seeds, prep, a)
            if found:
                return prep, a, found[0]
    return None


def collect_options(input) -> str:
    """The options of ``incline collect`` that depend on the layers' outcomes, from the
    collect rule's named inputs (``profiles``, ``fits``, ``snapshot_layer`` and
    ``snapshot_micro``, ``sliding_layer`` and ``sliding_micro``; any may be absent)."""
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


def check_fractions(fractions, preps) -> dict[str, list[float]]:
    """{prep: [fraction, ...]} from the config's ``alpha_fractions`` (one list for every
    preparation, or a mapping that names every preparation); each in [0, 1), else
    ValueError naming the key and the range."""
    preps = list(preps)
    if isinstance(fractions, dict):
        lacking = [p for p in preps if p not in fractions]
        if lacking:
            raise ValueError(f"alpha_fractions is a mapping but gives no fractions for "
                             f"preparation(s) {lacking}")
        by_prep = {p: list(fractions[p]) for p in preps}
    else:
        by_prep = {p: list(fractions) for p in preps}
    for p, fr in by_prep.items():
        for i, x in enumerate(fr):
            if not (isinstance(x, (int, float)) and 0.0 <= float(x) < 1.0):
                key = f"alpha_fractions.{p}[{i}]" if isinstance(fractions, dict) else f"alpha_fractions[{i}]"
                raise ValueError(f"{key} = {x!r}: a fraction of alpha_c must be in [0, 1)")
    return by_prep


def alphas_from_fractions(alpha_c, fractions, grid) -> list[str]:
    """The study's angles of a preparation (alpha wildcards): ``fractions`` of ``alpha_c``
    (degrees), each rounded down to a multiple of ``grid`` degrees (so that none reaches
    alpha_c), duplicates dropped, sorted. No angles when alpha_c is None or NaN (no static
    layer in the scan)."""
    if alpha_c is None or not math.isfinite(alpha_c):
        return []
    out = {round(math.floor(float(x) * alpha_c / grid + 1e-9) * grid, 6) for x in fractions}
    return [afmt(a) for a in sorted(out)]
