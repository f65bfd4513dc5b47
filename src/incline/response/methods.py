"""The response methods by name: the one registry that :func:`.api.respond`, ``incline
respond --method`` and the workflow's config schema (``params.method``, checked against it
by the tests) take their allowed values from. Each entry is a solver class of the
interface of :mod:`.solver`."""
from __future__ import annotations

from .dynamic import DynamicSolver
from .incremental import IncrementalSolver
from .linear import LinearSolver
from .solver import ResponseOptions, ResponseSolver

SOLVERS: dict[str, type[ResponseSolver]] = {
    s.name: s for s in (LinearSolver, IncrementalSolver, DynamicSolver)}
METHODS = tuple(SOLVERS)


def make_solver(method: str, layer_ds, options: ResponseOptions) -> ResponseSolver:
    """The solver of ``method`` built for one static layer (ValueError for an unknown name)."""
    if method not in SOLVERS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    return SOLVERS[method](layer_ds, options)
