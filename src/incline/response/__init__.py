"""Overload response and stress profiles (issue 5).

* :mod:`.coarse`      Goldhirsch-Goldenberg coarse-grained stress in the (t, n) frame.
* :mod:`.loads`       load points of a layer.
* :mod:`.solver`      the interface of the response methods (a solver per layer).
* :mod:`.methods`     the registry of the methods by name.
* :mod:`.linear`      linear response of the contact network (one sparse LU per layer).
* :mod:`.incremental` the quasi-static Coulomb path on that network.
* :mod:`.dynamic`     the DEM relaxation.
* :mod:`.profiles`    bottom profiles, sum rules, the ensemble **Profiles** dataset.
* :mod:`.api`         :func:`respond`, :func:`response_field`.
"""
from .api import respond, response_field, response_forces
from .profiles import reduce_profiles

__all__ = ["respond", "response_field", "response_forces", "reduce_profiles"]
