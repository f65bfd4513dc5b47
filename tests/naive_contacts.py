"""Plain-numpy static contact forces of the DEM contact model, for checking the response code.

Slow and obvious on purpose. Generalised displacements ``U`` (N, 3) = (u_x, u_y, phi) of
every grain from the reference state of a Layer dataset (substrate grains are kept at 0 by
the callers). For each contact (i, j), with the displaced branch ``l = l0 + u_j - u_i``:
``fn = fn0 + kn (|l0| - |l|)``; the tangential spring ``xi = xi0 + (u_j - u_i).t0 -
(R_i phi_i + R_j phi_j)`` with ``ft = -kt xi`` (``xi0 = -ft0 / kt``), or, for a contact
flagged sliding, ``ft = sign(ft0) mu fn``; the force on j is ``fn n + ft t`` with the
displaced ``n = l/|l|``, ``t = (-n_y, n_x)``, on i the opposite; torque ``-R ft`` on both.
"""
import numpy as np


def contact_force_vectors(ds, U, sliding=None):
    """Force vector of i on j (C, 2) and tangential force ft (C,) after displacement U."""
    x = ds["x"].values; y = ds["y"].values; R = ds["radius"].values
    ci = ds["contact_i"].values; cj = ds["contact_j"].values
    fn0 = ds["fn"].values; ft0 = ds["ft"].values
    kn = ds.attrs["kn"]; kt = ds.attrs["kt"]; mu = ds.attrs["mu"]; L = ds.attrs["L"]
    out = np.zeros((ci.size, 2)); fts = np.zeros(ci.size)
    for c in range(ci.size):
        i, j = ci[c], cj[c]
        l0 = np.array([x[j] - x[i], y[j] - y[i]])
        l0[0] -= L * np.rint(l0[0] / L)
        d0 = np.linalg.norm(l0)
        t0 = np.array([-l0[1], l0[0]]) / d0
        l = l0 + U[j, :2] - U[i, :2]
        d = np.linalg.norm(l)
        n = l / d
        fn = fn0[c] + kn * (d0 - d)
        if sliding is not None and sliding[c]:
            ft = np.sign(ft0[c]) * mu * fn
        else:
            xi = -ft0[c] / kt + (U[j, :2] - U[i, :2]) @ t0 - (R[i] * U[i, 2] + R[j] * U[j, 2])
            ft = -kt * xi
        out[c] = fn * n + ft * np.array([-n[1], n[0]])
        fts[c] = ft
    return out, fts


def generalized_forces(ds, U, sliding=None):
    """Net contact force and torque on every grain, shape (N, 3)."""
    R = ds["radius"].values
    ci = ds["contact_i"].values; cj = ds["contact_j"].values
    f, ft = contact_force_vectors(ds, U, sliding)
    out = np.zeros((R.size, 3))
    np.add.at(out[:, 0], cj, f[:, 0]); np.add.at(out[:, 0], ci, -f[:, 0])
    np.add.at(out[:, 1], cj, f[:, 1]); np.add.at(out[:, 1], ci, -f[:, 1])
    np.add.at(out[:, 2], cj, -R[cj] * ft); np.add.at(out[:, 2], ci, -R[ci] * ft)
    return out


def fd_stiffness(ds, mobile, sliding=None, h=1e-6):
    """Dense K = -d(generalised force)/dU over the mobile grains' dofs, central differences."""
    N = ds.sizes["grain"]
    idx = np.flatnonzero(mobile)
    n = 3 * idx.size
    K = np.zeros((n, n))
    for a in range(n):
        U = np.zeros((N, 3))
        U[idx[a // 3], a % 3] = h
        fp = generalized_forces(ds, U, sliding)[idx].ravel()
        U[idx[a // 3], a % 3] = -h
        fm = generalized_forces(ds, U, sliding)[idx].ravel()
        K[:, a] = -(fp - fm) / (2 * h)
    return K
