"""Contact-model parameters, derived from the physical inputs users think in.

Reduced units (docs/conventions.md): <d> = <m> = g = 1; time unit sqrt(<d>/g).

Normal force between overlapping discs i, j (overlap delta > 0, normal relative velocity
v_n > 0 when separating)::

    f_n = max(0, kn * delta - eta_ij * v_n),   eta_ij = 2 zeta sqrt(kn * m_eff),

with m_eff = m_i m_j / (m_i + m_j) (the mobile grain's mass against a fixed grain).
Because eta scales with sqrt(m_eff), every pair, whatever its masses, has the same
restitution coefficient. The force is never attractive: the contact ends when f_n first
reaches zero, slightly before delta does. The damping ratio zeta is chosen so that this
*clamped* model (not the textbook unclamped oscillator) gives exactly the configured
restitution ``e`` in a head-on binary collision; ``t_c`` is the duration of that
collision (time from first touch to f_n = 0) for the reference pair of two mean grains
(m_eff = <m>/2).  See :func:`clamped_collision`.

Tangential: a scalar elastic elongation xi (2D: the spring lives on the contact's
tangent, which rotates with the contact) grows with the relative tangential velocity of
the contact points, f_t = -kt xi, capped by |f_t| <= mu f_n; on sliding xi is rescaled
to -f_t / kt so that the spring sits on the Coulomb cone.

Rolling resistance (off by default, ``rolling_friction`` mu_r = 0): a spring-dashpot-slider
on the relative rolling of the pair, as LAMMPS ``pair granular ... rolling sds kr 0 mu_r``
(no rolling dashpot). Rolling velocity v_r = R_eff (w_j - w_i) with R_eff = R_i R_j /
(R_i + R_j); a scalar rolling displacement r (length, along the tangent, history per
contact like xi) grows by v_r dt; f_r = -kr r capped by |f_r| <= mu_r f_n (r rescaled to
-f_r / kr at the cap); the rolling moment M = R_eff f_r acts as torque +M on j, -M on i, so
|M| <= mu_r R_eff f_n. Rolling stiffness kr = kt (moment stiffness kr R_eff^2 per radian of
relative rotation; see docs/dem.md "Rolling resistance").

Time step: dt = dt_over_tc * t_c (default 1/50).
"""
from __future__ import annotations

import dataclasses
import functools
import math

from .. import config as C

M_EFF_REF = 0.5  # two mean grains


def clamped_collision(zeta: float, kn: float = 1.0, m_eff: float = 1.0):
    """(restitution, contact duration) of the clamped linear spring-dashpot.

    Underdamped oscillator x(t) = (v0/w) exp(-b t) sin(w t), b = zeta w0, w = w0 sqrt(1-zeta^2).
    The contact ends when the force kn x + 2 zeta w0 m x' first returns to zero (closed
    form below); the rebound speed is -x'(t_end), so e = -x'(t_end) / v0.
    """
    if not 0.0 <= zeta < 1.0:
        raise ValueError(f"damping ratio zeta must be in [0, 1), got {zeta}")
    w0 = math.sqrt(kn / m_eff)
    w = w0 * math.sqrt(1.0 - zeta * zeta)
    b = zeta * w0
    # force/m = w0^2 x + 2 b x'  with x = A e^{-bt} sin(wt), x' = A e^{-bt}(w cos - b sin)
    # zero when (w0^2 - 2 b^2) sin(wt) + 2 b w cos(wt) = 0  ->  wt = pi - atan2(2 b w, w0^2 - 2 b^2)
    phase = math.pi - math.atan2(2.0 * b * w, w0 * w0 - 2.0 * b * b)
    t_end = phase / w
    v_end = math.exp(-b * t_end) * (w * math.cos(phase) - b * math.sin(phase)) / w
    return -v_end, t_end


@functools.lru_cache(maxsize=64)
def zeta_for_restitution(e: float) -> float:
    """Damping ratio zeta giving restitution e in the clamped model (bisection)."""
    if not 0.0 < e <= 1.0:
        raise ValueError(f"restitution must be in (0, 1], got {e}")
    if e == 1.0:
        return 0.0
    lo, hi = 0.0, 0.999999
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if clamped_collision(mid)[0] > e:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@dataclasses.dataclass(frozen=True)
class ContactModel:
    """Physical inputs of the contact law (reduced units) and the derived constants."""
    kn: float = C.DEFAULT_KN
    kt_over_kn: float = C.DEFAULT_KT_OVER_KN
    mu: float = C.DEFAULT_MU
    restitution: float = C.DEFAULT_RESTITUTION
    dt_over_tc: float = C.DEFAULT_DT_OVER_TC
    rolling_friction: float = 0.0

    def __post_init__(self):
        from ..parameters import PARAMETERS   # the ranges of every parameter, in one table
        for name in ("kn", "kt_over_kn", "mu", "restitution", "dt_over_tc", "rolling_friction"):
            PARAMETERS[name].check(getattr(self, name), f"contact model: {name}")
        if self.rolling_friction > 0 and not self.kt_over_kn > 0:
            from ..errors import InputError
            raise InputError(f"contact model: rolling_friction = {self.rolling_friction} needs "
                             f"kt_over_kn > 0 (the rolling stiffness is kt), got {self.kt_over_kn}")

    @property
    def kr(self) -> float:
        """Rolling stiffness (force per length of rolling displacement), = kt."""
        return self.kt

    @property
    def kt(self) -> float:
        return self.kn * self.kt_over_kn

    @property
    def zeta(self) -> float:
        return zeta_for_restitution(self.restitution)

    @property
    def t_c(self) -> float:
        """Binary contact duration of two mean grains, sqrt(<d>/g)."""
        return clamped_collision(self.zeta, self.kn, M_EFF_REF)[1]

    @property
    def dt(self) -> float:
        return self.dt_over_tc * self.t_c

    def eta(self, m_eff):
        """Normal viscous coefficient of a pair, <m> / sqrt(<d>/g)."""
        return 2.0 * self.zeta * (self.kn * m_eff) ** 0.5

    def derived(self) -> dict:
        """The derived parameters, for reports and dataset attributes."""
        return dict(kn=self.kn, kt=self.kt, mu=self.mu, restitution=self.restitution,
                    zeta=self.zeta, t_c=self.t_c, dt=self.dt, dt_over_tc=self.dt_over_tc,
                    eta_ref=self.eta(M_EFF_REF),
                    gamma_n_ref=self.eta(M_EFF_REF) / M_EFF_REF)
