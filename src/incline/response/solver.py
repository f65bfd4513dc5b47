"""The interface of the response methods.

A response method is a solver class, registered by name in :mod:`.methods`: built once
per static layer, ``Solver(layer_ds, options)``, its ``point_loads(load_grains, thetas,
F0)`` gives the contact-force changes for every load, a :class:`ForceChanges`; the force
on ``load_grains[g]`` at angle ``thetas[m]`` (degrees) is ``F0 (sin theta, -cos theta)``
in the simulation frame (<m> g), applied at the grain's centre. :func:`..api.respond`
coarse-grains those changes into the bottom profiles the same way for every method.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple, Protocol

import numpy as np

from .coarse import Contacts


@dataclass(frozen=True)
class ResponseOptions:
    """The options of :func:`..api.respond` that shape a method's solve (each method
    reads its own): ``eps`` quasi-sliding threshold and ``reg`` regularisation of the
    network's linear solve (linear, incremental); ``slip_iterations`` Coulomb active-set
    re-solves (linear); ``dynamic_baseline``, ``dynamic_geometry`` and ``relaxation``
    (keyword arguments of :func:`.dynamic.respond_dynamic`) of the dynamic method."""
    eps: float
    reg: float
    slip_iterations: int = 0
    dynamic_baseline: str = "relaxed"
    dynamic_geometry: str = "baseline"
    relaxation: dict = field(default_factory=dict)


class Block(NamedTuple):
    """Force changes of one load at the angles ``theta`` (an index, or a slice of the
    angles): per contact of ``contacts``, ``f_t``, ``f_n`` (<m> g, (t, n) frame of the
    layer), shape ``(C,)`` for an index, ``(n_angles, C)`` for a slice."""
    theta: int | slice
    contacts: Contacts
    f_t: np.ndarray
    f_n: np.ndarray


@dataclass
class ForceChanges:
    """The contact-force changes of G loads at T angles, and the method's diagnostics.

    ``blocks[g]``: the :class:`Block` s of load g, which together cover every angle once.
    ``reference``: ``(contacts, f_t, f_n)`` or None; when given, the stress of these forces
    is subtracted from that of every block (a response taken as the stress after minus the
    stress before, each on its own geometry). ``valid``: (G, T) bool or None; False where
    the method has no response (those profiles are NaN). ``info``: name -> (long_name,
    units, (G, T) array), per (load, theta). ``attrs``: per-layer attributes of the method.
    ``forces``: ``{"dfn", "dft"}`` (G, T, C), the change of every static contact's force
    vector of i on j along its static n and t, or None where the method has no such form.
    """
    blocks: list
    info: dict
    attrs: dict
    reference: tuple | None = None
    valid: np.ndarray | None = None
    forces: dict | None = None


class ResponseSolver(Protocol):
    """What :mod:`.methods` registers: a class built once per static layer."""
    name: str

    def __init__(self, layer_ds, options: ResponseOptions) -> None: ...

    def point_loads(self, load_grains, thetas, F0) -> ForceChanges: ...
