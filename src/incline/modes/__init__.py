"""Vibration modes of static layers (issue 18): the dynamical matrix ``M^-1/2 K M^-1/2`` of
the contact network with every contact sticking or with the quasi-sliding contacts free to
slide, its spectrum, per-mode participation ratio and rotational fraction, the density of
states, omega*, zero modes against the rigidity count, and maps of the lowest modes.
Definitions: :mod:`.dynamical`, :mod:`.quantities`; defaults: :mod:`.defaults`;
docs/modes.md.
"""
from .analysis import aggregate, analyse_layer, default_parameters
from .dynamical import DynamicalMatrix, InputError

__all__ = ["DynamicalMatrix", "InputError", "aggregate", "analyse_layer", "default_parameters"]
