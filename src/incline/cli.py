"""The ``incline`` command: one subcommand per step of the study.

Each subcommand lives beside the module it drives, in ``incline/<module>/cli.py``,
as ``register(subparsers)`` adding a parser whose ``func`` attribute runs it. This file
only lists them, so that modules stay independent.
"""
from __future__ import annotations

import argparse
import importlib
import sys

# Modules that provide a ``cli.register(subparsers)``; listed explicitly.
SUBCOMMAND_MODULES = [
    "incline.dem.cli",
    "incline.elastic.cli",
    "incline.homogenise.cli",
    "incline.prepare.cli",
    "incline.response.cli",
    "incline.micro.cli",
    "incline.workflow.cli",
    "incline.modes.cli",
]


class InputError(ValueError):
    """Bad user input: reported as one clear line, exit status 2."""


def build_parser() -> argparse.ArgumentParser:
    from . import __version__
    p = argparse.ArgumentParser(prog="incline", description=__doc__.splitlines()[0])
    p.add_argument("--version", action="version", version=f"incline {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for mod in SUBCOMMAND_MODULES:
        importlib.import_module(mod).register(sub)
    return p


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        rc = args.func(args)
    except (InputError, ValueError) as exc:
        print(f"incline {args.command}: error: {exc}", file=sys.stderr)
        return 2
    return int(rc or 0)


if __name__ == "__main__":
    sys.exit(main())
