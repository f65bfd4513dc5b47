"""The DEM's contact law as the analyses use it: the Coulomb-cone tests, the mobilisation,
and the law's linearisation about a static state (numpy only, no solver).

Contact model (the DEM's, ``incline.dem``), for a pair i < j with branch ``l = r_j - r_i``,
``n = l/|l|``, ``t = (-n_y, n_x)``: force on j ``fn n + ft t``, on i the opposite, torque
``-R ft`` on both, ``fn = kn delta``, ``ft = -kt xi`` capped at ``mu fn`` (the Coulomb cone
``|ft| <= mu fn``). Forces in <m> g, lengths in <d>.

Coulomb-cone tests. ``on_cone(fn, ft, mu, tol)`` is ``|ft| >= mu fn (1 - tol)``, the
tangential force at the cone to the relative tolerance ``tol``; ``beyond_cone(fn, ft, mu,
tol)`` is ``|ft| > mu fn (1 + tol)``. Neither looks at the sign of ``fn``: which contacts
are closed is the caller's state. The tolerances the package uses are named here (they
mean different things, see each one's docstring), but for the quasi-sliding threshold
``incline.config.QUASI_SLIDING_EPS``, a parameter of the linear method and of the
microscopic analysis.

Linearisation about a static state (forces ``fn``, ``ft`` and branch length ``|l|`` held
fixed), with the 6-vectors over ``q = (u_i, phi_i, u_j, phi_j)`` of :func:`kinematic_vectors`
``a_n = (-n, 0, n, 0)``, ``a_t = (-t, 0, t, 0)``, ``a_xi = (-t, -R_i, t, -R_j)``:

    d delta = -a_n.q,   d xi = a_xi.q,   d beta = a_t.q / |l|   (rotation of the contact frame)
    dfn = -kn a_n.q,    dft = -kt a_xi.q  (sticking),  dft = s mu dfn  (sliding with sense s)
    change of the force vector on j:  dF = (dfn - ft dbeta) n + (dft + fn dbeta) t

and the contact's stiffness (:func:`contact_stiffness`) ``K = kn a_n a_n^T + kt a_xi a_xi^T
- (fn/|l|) a_t a_t^T + (ft/|l|) a_n a_t^T`` (the last two: the existing forces turning with
the frame; the ``ft`` term makes K non-symmetric); a sliding contact has ``s mu kn a_xi
a_n^T`` in place of the tangential spring, an open one no stiffness.

Rolling resistance (a layer with ``rolling_friction`` mu_r > 0; docs/dem.md): the rolling
moment ``M`` (torque +M on j, -M on i, <m> g <d>) adds the generalised force ``M a_r`` with
``a_r = (0, 0, -1, 0, 0, 1)`` (:func:`rolling_vector`; ``a_r.q`` the relative rotation
``phi_j - phi_i``). Rolling-sticking: ``dM = -k_roll a_r.q``, ``k_roll = kr R_eff^2`` (the
moment stiffness), stiffness ``k_roll a_r a_r^T``; at the rolling limit ``|M| = mu_r R_eff
fn`` ("sliding in rolling", sense ``s_r = sign(M)``): ``dM = s_r mu_r R_eff dfn``, stiffness
``s_r mu_r R_eff kn a_r a_n^T`` (:class:`Rolling`). M is a couple: it does not turn with the
contact frame and adds no geometric term.
"""
from __future__ import annotations

import numpy as np

LAYER_SLIDING_TOL = 1e-6
"""Relative tolerance of :func:`on_cone` for a contact of a static layer read from file to
count as sliding (its ``|ft|`` at the DEM's Coulomb cap ``mu fn`` to round-off): the
contacts on the cone at the start of the incremental path (``incremental.initial_state``)."""

RELAXATION_SLIDING_TOL = 1e-9
"""Relative tolerance of :func:`on_cone` for a contact of a DEM state to count as at the
Coulomb limit during a response relaxation (the ``n_slid`` diagnostic of the dynamic
method, sampled along the relaxation)."""

PATH_CONE_TOL = 1e-12
"""Relative tolerance of :func:`on_cone` on the incremental path: a sticking contact whose
forces, advanced linearly from event to event, lie this close to the cone is on it (the
round-off of those updates), and so is not inside it."""

TRIAL_SLIP_TOL = 1e-12
"""Relative tolerance of :func:`beyond_cone` in the linear method's ``n_would_slip`` count:
a sticking contact whose force after the response exceeds the cone by more than this (more
than round-off) would slip."""


def mobilisation(fn, ft, mu):
    """``|ft| / (mu fn)`` per contact (1 on the Coulomb cone; no guard on ``fn``)."""
    return np.abs(ft) / (mu * fn)


def on_cone(fn, ft, mu, tol):
    """True where ``|ft| >= mu fn (1 - tol)``: the tangential force at (or beyond) the
    Coulomb cone to the relative tolerance ``tol``. With ``tol = QUASI_SLIDING_EPS``: the
    quasi-sliding contacts, mobilisation ``>= 1 - eps`` where ``fn > 0``."""
    return np.abs(ft) >= mu * fn * (1.0 - tol)


def beyond_cone(fn, ft, mu, tol=0.0):
    """True where ``|ft| > mu fn (1 + tol)``: the tangential force outside the Coulomb cone
    by more than the relative tolerance ``tol`` (``tol = 0``: strictly outside)."""
    return np.abs(ft) > mu * fn * (1.0 + tol)


class Rolling:
    """The rolling resistance of the contacts of a layer (module docstring): per contact
    ``k_roll = kr R_eff^2`` (moment stiffness, <m> g <d> per radian), ``m_coef = mu_r R_eff``
    (the limit moment per unit fn, <d>) and the static moments ``mr``."""

    def __init__(self, mu_r, kr, Ri, Rj, mr):
        self.mu_r, self.kr = float(mu_r), float(kr)
        self.Ri, self.Rj = np.asarray(Ri, float), np.asarray(Rj, float)
        reff = self.Ri * self.Rj / (self.Ri + self.Rj)
        self.k_roll = self.kr * reff ** 2
        self.m_coef = self.mu_r * reff
        self.mr = np.asarray(mr, float)

    @classmethod
    def of_layer(cls, ds, ci, cj, R, mr=None):
        """The Rolling of a Layer dataset's contacts ``ci, cj`` (``mr`` default: the
        dataset's), or None where the layer has no rolling resistance."""
        mu_r = float(ds.attrs.get("rolling_friction", 0.0))
        if not mu_r > 0:
            return None
        return cls(mu_r, float(ds.attrs["kr"]), R[ci], R[cj],
                   ds["mr"].values if mr is None else mr)

    def limit(self, fn):
        """The limit moment ``mu_r R_eff fn`` of each contact."""
        return self.m_coef * fn

    def mobilisation(self, fn):
        """``|M| / (mu_r R_eff fn)`` per contact (1 at the rolling limit; no guard on fn)."""
        return np.abs(self.mr) / self.limit(fn)

    def at_limit(self, fn, tol, mr=None):
        """True where ``|M| >= mu_r R_eff fn (1 - tol)`` (as :func:`on_cone`)."""
        m = self.mr if mr is None else mr
        return np.abs(m) >= self.limit(fn) * (1.0 - tol)

    def extend(self, ri, rj):
        """The Rolling with more contacts, of radii ``ri, rj`` and no moment (near pairs)."""
        return Rolling(self.mu_r, self.kr, np.concatenate([self.Ri, ri]),
                       np.concatenate([self.Rj, rj]), np.concatenate([self.mr, np.zeros(len(ri))]))


def rolling_vector(C):
    """``a_r`` of C contacts (module docstring), shape (C, 6)."""
    a_r = np.zeros((C, 6))
    a_r[:, 2] = -1.0
    a_r[:, 5] = 1.0
    return a_r


def rolling_moment_rates(ur, dfn, roll: Rolling, active, rolling, rsign):
    """Changes of the rolling moments for relative rotations ``ur = a_r.q`` and normal force
    changes ``dfn``: ``(dM, dM_trial)``, ``dM_trial = -k_roll ur``; ``dM`` = ``dM_trial`` when
    rolling-sticking, ``rsign mu_r R_eff dfn`` at the rolling limit, 0 when open."""
    dm_trial = -roll.k_roll * ur
    dm = np.where(active, np.where(rolling, rsign * roll.m_coef * dfn, dm_trial), 0.0)
    return dm, dm_trial


def kinematic_vectors(nx, ny, Ri, Rj):
    """``a_n, a_t, a_xi`` of every contact (module docstring), shape (C, 6) each, over
    ``(u_x, u_y, phi)`` of grain i then of grain j."""
    C = nx.size
    tx, ty = -ny, nx
    z = np.zeros(C)
    a_n = np.column_stack([-nx, -ny, z, nx, ny, z])
    a_t = np.column_stack([-tx, -ty, z, tx, ty, z])
    a_xi = np.column_stack([-tx, -ty, -Ri, tx, ty, -Rj])
    return a_n, a_t, a_xi


def contact_stiffness(a_n, a_t, a_xi, fn, ft, ell, kn, kt, mu, active, sliding, sign,
                      rolling_terms=None):
    """6x6 tangent stiffness blocks (C, 6, 6) of contacts with kinematic vectors ``a_*``
    (C, 6), static forces ``fn``, ``ft`` and branch lengths ``ell`` (C,), in the states
    ``active`` (closed), ``sliding`` with ``sign`` (module docstring; zero when open).
    ``rolling_terms``: None (no rolling resistance) or ``(k_roll, m_coef, rolling, rsign)``
    of these contacts (:class:`Rolling`; ``rolling``: at the rolling limit, sense ``rsign``)."""
    ell = ell[:, None, None]
    Kl = (kn * a_n[:, :, None] * a_n[:, None, :]
          - (fn[:, None, None] / ell) * a_t[:, :, None] * a_t[:, None, :]
          + (ft[:, None, None] / ell) * a_n[:, :, None] * a_t[:, None, :])
    st = ~sliding
    Kl[st] += kt * a_xi[st, :, None] * a_xi[st, None, :]
    Kl[sliding] += ((sign[sliding] * mu * kn)[:, None, None]
                    * a_xi[sliding, :, None] * a_n[sliding, None, :])
    if rolling_terms is not None:
        k_roll, m_coef, rolling, rsign = rolling_terms
        a_r = rolling_vector(fn.size)
        rs = ~rolling
        Kl[rs] += k_roll[rs, None, None] * a_r[rs, :, None] * a_r[rs, None, :]
        Kl[rolling] += ((rsign[rolling] * m_coef[rolling] * kn)[:, None, None]
                        * a_r[rolling, :, None] * a_n[rolling, None, :])
    Kl[~active] = 0.0
    return Kl


def spring_force_rates(un, uxi, kn, kt, mu, active, sliding, sign):
    """Changes of the spring forces for relative displacements ``un = a_n.q``, ``uxi =
    a_xi.q``: ``(dfn, dft, dft_trial)`` with ``dfn = -kn un`` (closed contacts; 0 when
    open), the elastic trial ``dft_trial = -kt uxi``, and ``dft`` = ``dft_trial`` when
    sticking, ``sign mu dfn`` when sliding (on the cone), 0 when open (rotating contact
    frame, <m> g per unit of q)."""
    dfn = np.where(active, -kn * un, 0.0)
    dft_trial = -kt * uxi
    dft = np.where(active, np.where(sliding, sign * mu * dfn, dft_trial), 0.0)
    return dfn, dft, dft_trial


def frame_rotation(ut, ell, active):
    """``d beta = a_t.q / |l|`` of the closed contacts (rad per unit of q), 0 when open."""
    return np.where(active, ut / ell, 0.0)


def force_vector_change(fn, ft, dfn_spring, dft_spring, dbeta):
    """``(dfn, dft)``: the change of the force vector of i on j projected on the static frame
    (n, t), from the spring-force changes and the frame rotation ``dbeta`` (module
    docstring: ``dF = (dfn - ft dbeta) n + (dft + fn dbeta) t``)."""
    return dfn_spring - ft * dbeta, dft_spring + fn * dbeta
