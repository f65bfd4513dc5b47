"""Overload response and stress profiles (issue 5).

* :mod:`.coarse`   Goldhirsch-Goldenberg coarse-grained stress in the (t, n) frame.
* :mod:`.loads`    load points of a layer.
* :mod:`.linear`   linear response of the contact network (one sparse LU per layer).
* :mod:`.profiles` bottom profiles, sum rules, the ensemble **Profiles** dataset.
* :mod:`.api`      :func:`respond`, :func:`response_field`.
* ``dynamic``      the DEM relaxation (written with the engine; optional here).
"""
from .api import respond, response_field, response_forces
from .profiles import reduce_profiles

__all__ = ["respond", "response_field", "response_forces", "reduce_profiles"]
