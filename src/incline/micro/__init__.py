"""Microscopic analysis of static layers (issue 6): coordination Z and Z*, packing
fraction, friction mobilisation, quasi-sliding contacts, redundancy S, contact-angle
distribution with its Fourier fit and characteristic angles; and their aggregation over
the seeds of one (prep, alpha). Definitions: :mod:`incline.micro.analysis` and
``docs/micro.md``; defaults: :mod:`incline.micro.defaults`.
"""
from .aggregate import aggregate
from .analysis import analyse_layer, default_parameters, flowing_placeholder

__all__ = ["analyse_layer", "aggregate", "flowing_placeholder", "default_parameters"]
