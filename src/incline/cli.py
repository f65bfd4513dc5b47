"""The ``incline`` command: one subcommand per step of the study.

Each subcommand lives beside the module it drives, in ``incline/<module>/cli.py``,
as ``register(subparsers)`` adding a parser whose ``func`` attribute runs it. This file
only lists them, so that modules stay independent.

Errors: an expected error (a missing, unreadable or wrong-kind file, a bad value, an
output that cannot be written) is one line ``incline COMMAND: error: ...`` on stderr and
exit status 2, no traceback (``--debug``: the traceback too). Anything else is a bug
and keeps its traceback.
"""
from __future__ import annotations

import argparse
import importlib
import sys

from .errors import InputError

__all__ = ["InputError", "build_parser", "main"]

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
    "incline.alpha_c_study.cli",
]

EXPECTED = (InputError, ValueError, OSError)   # reported on one line, exit status 2


class Parser(argparse.ArgumentParser):
    """argparse with one-line usage errors (``incline COMMAND: error: ...``, status 2)."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    from . import __version__
    p = Parser(prog="incline", description=__doc__.splitlines()[0])
    p.add_argument("--version", action="version", version=f"incline {__version__}")
    p.add_argument("--debug", action="store_true",
                   help="show the traceback of expected errors too")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for mod in SUBCOMMAND_MODULES:
        importlib.import_module(mod).register(sub)
    return p


def main(argv=None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:   # --help, --version, or a usage error (printed already)
        return int(exc.code or 0)
    try:
        rc = args.func(args)
    except EXPECTED as exc:
        if args.debug:
            raise
        msg = " ".join(str(exc).split()) or type(exc).__name__
        print(f"incline {args.command}: error: {msg}", file=sys.stderr)
        return 2
    return int(rc or 0)


if __name__ == "__main__":
    sys.exit(main())
