"""A tool that some tests need (lammps, snakemake): where it is missing they skip with the
reason, unless the environment variable INCLINE_REQUIRE_<TOOL> is set (to anything but
"", "0", "false", "no"): then they fail, so that a broken install cannot pass as a skip.
``make test`` (and so CI, .ci/run) sets it for every tool the Makefile installs.

Importable from the test files (pytest puts tests/ on sys.path).
"""
from __future__ import annotations

import os

import pytest


def is_required(tool: str) -> bool:
    """Whether INCLINE_REQUIRE_<TOOL> says ``tool`` must be there."""
    flag = os.environ.get(f"INCLINE_REQUIRE_{tool.upper()}", "")
    return flag.strip().lower() not in ("", "0", "false", "no")


def missing(tool: str, reason: str):
    """Fail the test (the tool is required here) or skip it, saying why. Call it from a test
    or a fixture, not at import: a failure there would stop the whole session."""
    if is_required(tool):
        pytest.fail(f"{tool} is required here (INCLINE_REQUIRE_{tool.upper()} is set) but "
                    f"{reason}", pytrace=False)
    pytest.skip(f"{reason} (set INCLINE_REQUIRE_{tool.upper()}=1 to make this a failure)")
