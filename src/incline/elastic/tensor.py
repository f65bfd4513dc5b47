"""The orthotropic numbers (tau, R, T, nu21) of a 2D stiffness tensor, in the (n, t) frame.

Input: a stiffness in Voigt order ``(nn, tt, tn)`` with engineering shear strain,
``(sigma_nn, sigma_tt, sigma_tn) = C (eps_nn, eps_tt, 2 eps_tn)``, tension positive (the
sign of elasticity textbooks; a compression-positive stress change is ``-C eps``), any
units. This is the representation of :func:`incline.elastic.stroh.stiffness_nt`, the
inverse of the paper's compliance W_tau (Eq. Wtau) up to the factor 2 on the shear
strain.

The axes (1, 2) are ``e1 = cos(tau) n_hat + sin(tau) t_hat``, ``e2 = -sin(tau) n_hat +
cos(tau) t_hat`` (docs/conventions.md). A general 2D tensor has six constants, an
orthotropic one four and an angle: the tensor is first symmetrized (``(C + C^T)/2``: the
prestress terms of a tangent stiffness are not symmetric), then tau is the angle at which
the shear-normal couplings of the compliance, ``S'_13`` and ``S'_23`` in the rotated frame,
are smallest in the sense of ``S'_13^2 + S'_23^2`` (zero for an orthotropic tensor), and
the orthotropic moduli are read off the rotated compliance:
``1/E1 = S'_11``, ``1/E2 = S'_22``, ``nu21 / E2 = -S'_12``, ``1/G = S'_33``; tau is shifted
by 90 degrees if needed so that ``E2 <= E1`` (the fit's labelling, T <= 1).
``coupling`` (the relative size of what is left, ``sqrt(S'_13^2 + S'_23^2) / |S'|``) says
how far from orthotropic the tensor is; ``asymmetry`` ``|C - C^T| / |C|``.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize_scalar

_GRID = np.arange(0.0, 180.0, 0.5)


def rotation_voigt(tau):
    """The 3x3 matrix mapping the stress ``(nn, tt, tn)`` to ``(11, 22, 12)`` for axes at
    tau (degrees) from +n towards +t; it is the paper's Q (Eq. defQ)."""
    a = math.radians(tau)
    c, s = math.cos(a), math.sin(a)
    return np.array([[c * c, s * s, 2 * c * s],
                     [s * s, c * c, -2 * c * s],
                     [-c * s, c * s, c * c - s * s]])


def rotated_compliance(S, tau):
    """Engineering-shear compliance ``S`` (nn, tt, tn) expressed in the axes (1, 2) at tau.

    Strain with engineering shear transforms with ``Q^-T``: ``e' = Q^-T e``, ``s' = Q s``,
    so ``S' = Q^-T S Q^-1``.
    """
    Q = rotation_voigt(tau)
    Qi = np.linalg.inv(Q)
    return Qi.T @ S @ Qi


def _coupling(S, tau):
    Sp = rotated_compliance(S, tau)
    return Sp[0, 2] ** 2 + Sp[1, 2] ** 2


def orthotropic_from_stiffness(C) -> dict:
    """tau (degrees, [0, 180)), R, T, nu21, nu12, G_over_E1, E2_over_E1, E1 (units of C),
    ``coupling`` and ``asymmetry`` of a Voigt stiffness (module docstring).

    Raises ValueError if C is not finite or its symmetric part is not positive definite
    (not a stable material)."""
    C = np.asarray(C, float)
    if C.shape != (3, 3) or not np.all(np.isfinite(C)):
        raise ValueError(f"stiffness must be a finite 3x3 matrix, got shape {C.shape}")
    Cs = 0.5 * (C + C.T)
    ev = np.linalg.eigvalsh(Cs)
    if not ev[0] > 0:
        raise ValueError(f"stiffness is not positive definite (eigenvalues {ev.tolist()})")
    S = np.linalg.inv(Cs)
    g = np.array([_coupling(S, t) for t in _GRID])
    k = int(np.argmin(g))
    res = minimize_scalar(lambda t: _coupling(S, t), bounds=(_GRID[k] - 0.5, _GRID[k] + 0.5),
                          method="bounded", options={"xatol": 1e-10})
    tau = float(res.x)
    Sp = rotated_compliance(S, tau)
    if Sp[0, 0] > Sp[1, 1]:          # axis 1 the softer: swap the labels
        tau += 90.0
        Sp = rotated_compliance(S, tau)
    E1, E2 = 1.0 / Sp[0, 0], 1.0 / Sp[1, 1]
    nu21 = -0.5 * (Sp[0, 1] + Sp[1, 0]) * E2
    G = 1.0 / Sp[2, 2]
    T = E2 / E1
    R = E2 / (2.0 * G) - nu21
    return {"tau": tau % 180.0, "R": R, "T": T, "nu21": nu21, "nu12": nu21 / T,
            "G_over_E1": G / E1, "E2_over_E1": T, "E1": E1,
            "coupling": math.sqrt(Sp[0, 2] ** 2 + Sp[1, 2] ** 2) / np.linalg.norm(Sp),
            "asymmetry": float(np.linalg.norm(C - C.T) / np.linalg.norm(C))}


def directional_modulus(C, psi):
    """Young modulus ``1 / S'_11`` along the direction at ``psi`` degrees from +n towards +t
    (uniaxial stress along it), for a Voigt stiffness ``C`` (nn, tt, tn), units of C."""
    S = np.linalg.inv(0.5 * (np.asarray(C, float) + np.asarray(C, float).T))
    return np.array([1.0 / rotated_compliance(S, p)[0, 0] for p in np.atleast_1d(psi)])
