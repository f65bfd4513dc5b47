"""Every tolerance, numerical policy and default of the package, in one place.

Reduced units throughout: <d> = <m> = g = 1 (docs/conventions.md).
"""

# Numba policy: no fastmath anywhere (reassociation and FMA change force sums from
# machine to machine, which would break bit-for-bit reproducibility).
FASTMATH = False
NUMBA_OPTS = dict(cache=True, fastmath=FASTMATH, nogil=True)

# Contact model defaults (issue 2).
DEFAULT_KN = 1000.0          # normal stiffness, <m> g / <d>
DEFAULT_KT_OVER_KN = 0.5     # kt / kn
DEFAULT_MU = 0.5             # Coulomb friction coefficient
DEFAULT_RESTITUTION = 0.5    # normal coefficient of restitution (binary, equal masses)
DEFAULT_DT_OVER_TC = 1.0 / 50.0
DEFAULT_D_MIN = 0.8          # polydispersity: diameters uniform in [D_MIN, D_MAX] <d>
DEFAULT_D_MAX = 1.2

# Static-equilibrium criterion (dem.equilibrium): every mobile grain's unbalanced force
# below FORCE_TOL * its weight, unbalanced torque below FORCE_TOL * weight * radius, and
# kinetic energy per mobile grain below KE_TOL <m> g <d>, all held for HOLD_TIME.
STATIC_FORCE_TOL = 1e-4
STATIC_KE_TOL = 1e-8
STATIC_HOLD_TIME = 1.0       # sqrt(<d>/g)

# Failure detection.
MAX_OVERLAP_FRACTION = 0.5   # overlap / smaller radius beyond which the run stops loudly (docs/dem.md)

# Analysis defaults.
COARSE_GRAINING_W = 6.0      # <d>
QUASI_SLIDING_EPS = 0.01
F0 = 1.0                     # <m> g
