"""Orthotropic elastic slab model and its fit to stress-response profiles (issue 3).

Stands alone: imports neither ``incline.dem`` nor ``incline.response``.

- :func:`response_profiles` the stress response sigma_ij h / F0 of the paper's appendix.
- :func:`moduli` / :func:`moduli_inverse` the map (R, T, nu21) <-> (G/E1, E2/E1, nu12, nu21).
- :func:`fit_profiles` the fit of (tau, R, T, nu21) to a Profiles dataset (Eq. DefDelta).
"""
from .model import COMPONENTS, check_material, response_profiles
from .moduli import TABLE1, moduli, moduli_inverse, table1_parameters

__all__ = ["COMPONENTS", "TABLE1", "check_material", "fit_profiles", "moduli",
           "moduli_inverse", "response_profiles", "table1_parameters"]


def __getattr__(name):
    # the fit pulls in scipy.optimize and xarray; import it on first use
    if name == "fit_profiles":
        from .fit import fit_profiles
        return fit_profiles
    raise AttributeError(name)
