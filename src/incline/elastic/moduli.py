"""The map between the paper's dimensionless numbers (R, T, nu21) and the moduli ratios.

With the stiff modulus E1 as the unit (Eq. defTandR):

    T = E2 / E1 = nu21 / nu12,    R = E2 (1/G - nu12/E1 - nu21/E2) / 2 = E2 / (2 G) - nu21,

so  E2/E1 = T,  nu12 = nu21 / T,  G/E1 = T / (2 (R + nu21)).
"""
from __future__ import annotations

import numpy as np

from .model import check_material


def moduli(R, T, nu21):
    """Moduli ratios of a material given by (R, T, nu21).

    Returns a dict with ``G_over_E1``, ``E2_over_E1``, ``nu12``, ``nu21``. Raises
    ValueError (naming the condition) if the numbers are not a valid material.
    """
    R, T, nu21 = float(R), float(T), float(nu21)
    check_material(R, T, nu21)
    return {"G_over_E1": T / (2.0 * (R + nu21)), "E2_over_E1": T,
            "nu12": nu21 / T, "nu21": nu21}


def moduli_inverse(G_over_E1, E2_over_E1, nu21):
    """(R, T, nu21) of a material given by G/E1, E2/E1 and nu21 (inverse of
    :func:`moduli`). Returns a dict with ``R``, ``T``, ``nu21``."""
    g, T, nu21 = float(G_over_E1), float(E2_over_E1), float(nu21)
    if not (np.isfinite(g) and g > 0):
        raise ValueError(f"invalid material: G/E1 must be positive (G/E1 = {g})")
    R = T / (2.0 * g) - nu21
    check_material(R, T, nu21)
    return {"R": R, "T": T, "nu21": nu21}


# The paper's table 1 (FittingParam): (alpha, prep) -> G/E1, E2/E1, nu21, tau (degrees).
TABLE1 = {
    (0.0, "GG"): {"G_over_E1": 0.403, "E2_over_E1": 0.80, "nu21": 0.20, "tau": 93.0},
    (0.0, "RL"): {"G_over_E1": 0.303, "E2_over_E1": 0.69, "nu21": 0.23, "tau": 93.0},
    (0.0, "AV"): {"G_over_E1": 0.275, "E2_over_E1": 0.71, "nu21": 0.26, "tau": 91.0},
    (20.0, "GG"): {"G_over_E1": 0.262, "E2_over_E1": 0.49, "nu21": 0.17, "tau": 66.0},
    (20.0, "AV"): {"G_over_E1": 0.248, "E2_over_E1": 0.93, "nu21": 0.27, "tau": 94.0},
}


def table1_parameters(alpha, prep):
    """(tau, R, T, nu21) of a row of the paper's table 1."""
    row = TABLE1[(float(alpha), prep)]
    m = moduli_inverse(row["G_over_E1"], row["E2_over_E1"], row["nu21"])
    return {"tau": row["tau"], "R": m["R"], "T": m["T"], "nu21": m["nu21"]}
