"""What sets alpha_c (issue 19): the adaptive alpha_c scan run for *variants* of the layer.

A variant is a named set of ``incline prepare`` options (any PrepareConfig field: kn,
restitution, kt_over_kn, base_spacing, base_d_scale, max_time, ...) with ``n_grains`` and
``aspect`` (the thickness h ~ sqrt(N aspect a / phi)), and optionally its own ``preps`` and
first bracket ``alphas``. For each variant and preparation the workflow
(workflow/rules/alpha_c_study.smk) runs the adaptive scan of
:func:`incline.prepare.alpha_c.next_angles` (bracket, then bisect the crossing of the static
fraction 1/2 to ``resolution``) with every seed of the study, one Layer file per
(variant, prep, alpha, seed) and one round state per checkpoint, so that a killed run
recomputes only what is missing. :mod:`.collect` turns the layers into one AlphaCStudy
dataset (alpha_c, the transition, the static fraction per angle, phi and h per
(variant, prep)); :mod:`incline.figures.alpha_c_study` draws it.

:func:`resolve` reads the config's ``alpha_c_study`` section (schema:
workflow/schemas/config.schema.yaml) into the options of each variant's layers, checking
every variant's options with the preparation's own checks before any job runs. Lengths in
<d>, angles in degrees, stiffnesses in <m> g / <d>.
"""
from __future__ import annotations

import re

#: variant keys that are not options of ``incline prepare``
STUDY_KEYS = ("preps", "alphas", "resolution")
#: a variant's name becomes a path component and a wildcard
VARIANT_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_-]*")


def resolve(P: dict) -> dict:
    """{variant: {"preps": [...], "alphas": {prep: [alpha wildcard, ...]}, "resolution": deg,
    "options": {prepare option: value}}} of the resolved scale ``P``'s ``alpha_c_study`` section, for
    the variants it runs (``run``, or every variant). A variant's options are, in order of
    precedence: its own, the study's ``max_time``, the scale's ``prepare_options``, ``mu``,
    ``kn``, ``n_grains`` and ``aspect``. Raises ValueError naming the key."""
    from ..prepare.settings import PrepareConfig
    from ..workflow.design import alphas_by_prep
    from ..workflow.settings import yaml_words

    study = P["alpha_c_study"]
    variants = study.get("variants") or {}
    run = study.get("run")
    names = list(variants) if run is None else list(run)
    unknown = [n for n in names if n not in variants]
    if unknown:
        raise ValueError(f"alpha_c_study.run: unknown variant(s) {unknown}; the study "
                         f"defines {sorted(variants)}")
    ref = study.get("reference")
    if ref is not None and ref not in variants:
        raise ValueError(f"alpha_c_study.reference: {ref!r} is not a variant; the study "
                         f"defines {sorted(variants)}")
    if ref is not None and ref not in names:   # else the collect refuses it, after every scan
        raise ValueError(f"alpha_c_study.run: {names} leaves out the reference variant "
                         f"{ref!r}, which the study compares every variant with; add it to "
                         f"run, or set alpha_c_study.reference to one of run")
    fields = set(PrepareConfig.__dataclass_fields__) - {"prep", "alpha", "seed"}
    out = {}
    for name in names:
        where = f"alpha_c_study.variants.{name}"
        if not VARIANT_NAME.fullmatch(str(name)):
            raise ValueError(f"{where}: a variant's name is letters, digits, '_' and '-', "
                             "starting with a letter or a digit")
        v = dict(variants[name] or {})
        bad = sorted(set(v) - fields - set(STUDY_KEYS))
        if bad:
            raise ValueError(f"{where}: unknown option(s) {bad}; a variant takes "
                             f"{list(STUDY_KEYS)} and the options of `incline prepare`: "
                             f"{sorted(fields)}")
        preps = list(v.pop("preps", None) or study["preps"])
        alphas = alphas_by_prep(v.pop("alphas", None) or study["alphas"], preps)
        resolution = v.pop("resolution", None) or study["resolution"]
        if not (isinstance(resolution, (int, float)) and 0 < resolution <= 45):
            raise ValueError(f"{where}.resolution = {resolution!r}: a number in (0, 45] degrees")
        opts = {"n_grains": P["n_grains"], "aspect": P["aspect"], "mu": P["mu"], "kn": P["kn"]}
        opts.update(P["prepare_options"])
        opts["max_time"] = study["max_time"]
        opts.update(yaml_words(v))
        for prep in preps:
            try:
                cfg = PrepareConfig(prep=prep, alpha=0.0, **opts)
            except TypeError as exc:
                raise ValueError(f"{where}: {exc}") from None
            try:
                cfg.validate()
            except ValueError as exc:
                raise ValueError(f"{where} ({prep}): {exc}") from None
        out[name] = {"preps": preps, "alphas": alphas, "resolution": float(resolution),
                     "options": opts}
    return out
