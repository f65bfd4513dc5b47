"""The config as the workflow's rules read it: values given with ``snakemake --config`` read
back as numbers, a scale merged with the top-level keys, the preparation's options checked
before any job runs, options written as command-line flags, and a hash of the code of the
cheap rules (a param, so that editing that code reruns them)."""
from __future__ import annotations

import copy
import math
import re
import shlex
from pathlib import Path

from ..io import source_hash  # noqa: F401  (the workflow's code rerun triggers import it from here)

# A scale's name becomes part of every path and of the jobs' command lines: letters,
# digits, '_', '.', '-', starting with a letter or digit.
SCALE_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")


def typed(value):
    """Numbers, booleans and null inside lists and mappings given with --config arrive as
    strings (Snakemake reads them with YAML's BaseLoader): read them back as YAML scalars."""
    if isinstance(value, dict):
        return {k: typed(v) for k, v in value.items()}
    if isinstance(value, list):
        return [typed(v) for v in value]
    if isinstance(value, str):
        import yaml

        try:
            parsed = yaml.safe_load(value)
        except yaml.YAMLError:
            return value
        if parsed is None and value.strip() in ("null", "~"):  # a key reset to its default
            return None
        return parsed if isinstance(parsed, (bool, int, float)) else value
    return value


def yaml_words(options: dict) -> dict:
    """``options`` (name -> value, for `incline prepare`) with a boolean given for a choice
    of words that has on/off read back as the word: YAML 1.1 reads ``flow_detect: on``
    as True in config.yaml, and ``typed`` does the same for ``--config``, so without this
    an on/off choice could not be set from the config at all."""
    from incline.parameters import PARAMETERS

    out = dict(options)
    for name, value in options.items():
        p = PARAMETERS.get(name)
        if isinstance(value, bool) and p is not None and p.choices:
            word = "on" if value else "off"
            if word in p.choices:
                out[name] = word
    return out


def merge(base, over):
    """``over`` on top of ``base``; mappings merged key by key, anything else replaced."""
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


ANGLE_KEYS = ("alphas", "alpha_fractions")


def angles_choice(scale, top, where):
    """The scale's parameters with its choice of angles settled against the top level's:
    ``alphas`` and ``alpha_fractions`` are two ways to give the study's angles, so one
    given at the top level replaces the scale's other; both at one level: ValueError."""
    for level, name in ((scale, where), (top, "the top level")):
        if all(level.get(k) is not None for k in ANGLE_KEYS):
            raise ValueError(f"{name} gives both alphas and alpha_fractions; give one")
    out = dict(scale)
    for k, other in (ANGLE_KEYS, ANGLE_KEYS[::-1]):
        if top.get(k) is not None:
            out.pop(other, None)
    return out


def check_scale_name(name):
    """Refuse a scale name that would not be a safe path component and shell word."""
    if not isinstance(name, str) or not SCALE_NAME.fullmatch(name):
        raise ValueError(f"scale name {name!r}: use letters, digits, '_', '.' and '-' only, "
                         "starting with a letter or a digit")


def check_finite(value, where="config"):
    """Refuse NaN and infinite numbers anywhere in a config mapping (JSON-schema ranges are
    comparisons, which NaN passes); the error names the key path."""
    if isinstance(value, dict):
        for k, v in value.items():
            check_finite(v, f"{where}.{k}" if where else str(k))
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            check_finite(v, f"{where}[{i}]")
    elif isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"{where} = {value}: must be a finite number")


def check_command_options(command, options, positionals=("IN.nc",)):
    """Parse the options a config passes to ``incline COMMAND`` (e.g. ``fit_options``) with
    that command's own parser, before any job runs; raises ValueError with the parser's
    message (unknown option, wrong type, out of range)."""
    import argparse

    from incline.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    cmd = sub.choices[command]

    def refuse(message):
        raise ValueError(f"{command}_options: {message}")

    cmd.error = refuse
    argv = [*positionals, "--out", "OUT.nc", *shlex.split(cli_options(options))]
    try:
        cmd.parse_args(argv)
    except SystemExit:  # --help or a parser that exits on its own
        refuse(f"cannot be parsed: {options!r}")


def check_prepare_options(P, prep, n_grains, aspect, max_time=None):
    """The preparation's own checks on a resolved scale ``P`` (N too small for the layer,
    ``max_time`` too short for the protocol's stages, unknown or out-of-range
    ``prepare_options``); raises ValueError naming the option."""
    from incline.prepare.settings import PrepareConfig

    extra = dict(P["prepare_options"])
    fields = set(PrepareConfig.__dataclass_fields__) - {"prep", "alpha", "seed", "n_grains"}
    unknown = sorted(set(extra) - fields)
    if unknown:
        raise ValueError(
            f"prepare_options: unknown option(s) {unknown}; "
            f"`incline prepare --help` lists them: {sorted(fields)}"
        )
    extra.update(aspect=float(aspect), mu=float(P["mu"]), kn=float(P["kn"]),
                 **_rolling(P))
    if max_time is not None:
        extra.update(max_time=float(max_time))
    try:
        PrepareConfig(prep=prep, alpha=0.0, n_grains=int(n_grains), **extra).validate()
    except TypeError as exc:
        raise ValueError(str(exc)) from None


def cli_options(options) -> str:
    """A mapping name -> value as command-line options ``--name value`` (sorted by name;
    lists spread, True a bare flag, False and None left out). Every value is one shell word
    (quoted where it needs it: a number is written as it is)."""
    out = []
    for name, value in sorted(options.items()):
        flag = "--{}".format(str(name).replace("_", "-"))
        if value is True:
            out.append(flag)
        elif value is False or value is None:
            continue
        elif isinstance(value, (list, tuple)):
            spread = " ".join(shlex.quote(str(v)) for v in value)
            out.append(f"{flag} {spread}")
        else:
            out.append(f"{flag} {shlex.quote(str(value))}")
    return " ".join(out)


def prepare_options(P, n_grains, aspect, max_time) -> str:
    """The options of ``incline prepare`` of a resolved scale ``P`` for a layer of
    ``n_grains`` grains, ``aspect`` and ``max_time``."""
    opts = dict(P["prepare_options"])
    opts.update(n_grains=n_grains, aspect=aspect, mu=P["mu"], kn=P["kn"], max_time=max_time,
                **_rolling(P))
    return cli_options(opts)


def _rolling(P) -> dict:
    """``rolling_friction`` of a resolved scale as a prepare option, only when it is on (at 0
    the commands, and so the study's outputs, are those of the model without it)."""
    mu_r = float(P.get("rolling_friction", 0.0))
    return {"rolling_friction": mu_r} if mu_r > 0 else {}
