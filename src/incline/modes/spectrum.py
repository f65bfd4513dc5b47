"""Eigen-solves of a dynamical matrix: every mode (dense ``eigh``) or the lowest k modes
(shift-invert Lanczos, ``scipy.sparse.linalg.eigsh``).

Both return ``(omega_sq, vectors)``: eigenvalues ascending (units g / <d>, i.e.
``omega^2`` in ``g / <d>``) and orthonormal mass-weighted eigenvectors as columns, or
``None`` for the vectors when they are not asked for.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

METHODS = ("full", "lowest")


def full_spectrum(D, vectors=True):
    """Every eigenpair of the symmetric matrix D (sparse or dense), by LAPACK's dsyevr
    on one dense copy (overwritten): memory about 2 n^2 doubles with vectors."""
    A = D.toarray() if sp.issparse(D) else np.array(D, float)
    if not vectors:
        return sla.eigh(A, eigvals_only=True, overwrite_a=True, driver="evr",
                        check_finite=False), None
    w, v = sla.eigh(A, overwrite_a=True, driver="evr", check_finite=False)
    return w, v


def lowest_modes(D, k, shift, vectors=True):
    """The k eigenpairs of the symmetric sparse D nearest ``shift`` (below its lowest
    eigenvalue for a positive semi-definite D: then the k lowest), by shift-invert Lanczos
    on one sparse LU of ``D - shift I``; sorted ascending."""
    n = D.shape[0]
    if k >= n - 1:                          # ARPACK needs k < n - 1: solve densely
        w, v = full_spectrum(D, vectors)
        return w[:k], (v[:, :k] if vectors else None)
    A = (D - shift * sp.identity(n, format="csc")).tocsc()
    lu = spla.splu(A)
    op = spla.LinearOperator((n, n), matvec=lu.solve, dtype=float)
    v0 = np.ones(n) / np.sqrt(n)           # deterministic start: same numbers every run
    w, v = spla.eigsh(D, k=k, sigma=shift, which="LM", OPinv=op, v0=v0,
                      return_eigenvectors=True)
    order = np.argsort(w)
    return w[order], (v[:, order] if vectors else None)


def spectrum(D, method="full", k=200, shift=0.0, vectors=True):
    """Dispatch on ``method`` ("full" or "lowest"); see :func:`full_spectrum`,
    :func:`lowest_modes`."""
    if method == "full":
        return full_spectrum(D, vectors)
    if method == "lowest":
        return lowest_modes(D, int(k), float(shift), vectors)
    raise ValueError(f"eigen-solver method {method!r}; choose one of {list(METHODS)}")
