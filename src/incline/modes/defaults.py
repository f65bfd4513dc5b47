"""Defaults and tolerances of the vibration-mode analysis (``incline.modes``), in one place.

Reduced units (docs/conventions.md): frequencies in ``sqrt(g / <d>)``; the frequency grids
below are in units of ``omega_0 = sqrt(kn / <m>)``. ``docs/modes.md`` says why each value
was chosen.
"""
from incline.micro.defaults import EPSILON  # quasi-sliding: mobilisation >= 1 - EPSILON

CONTACT_RULES = ("sticking", "sliding")

# A mode is a zero (floppy) mode when |omega^2| <= ZERO_TOL * kn / <m>.
ZERO_TOL = 1e-8
# A negative omega^2 below -NEGATIVE_TOL * kn / <m> is an instability, not round-off.
NEGATIVE_TOL = ZERO_TOL

# Density of states D(omega): linear bins of DOS_BIN omega_0 on [0, DOS_MAX] omega_0.
DOS_BIN = 0.025
DOS_MAX = 4.0
# Soft modes: non-zero modes with omega < SOFT_OMEGA omega_0 (their fraction of the dofs;
# about 1 % of the modes of an N = 900 layer, within the lowest 200 at N = 3600).
SOFT_OMEGA = 0.2
# omega*: where the reduced DOS D(omega)/omega (constant under the 2D Debye law), after a
# running mean over SMOOTH_BINS bins, has fallen below DEBYE_FRACTION of its maximum.
SMOOTH_BINS = 5
DEBYE_FRACTION = 0.8

# Spatial maps: the per-grain displacement fields of the N_MAPS lowest non-zero modes.
N_MAPS = 6

# Eigen-solver: "full" (dense eigh, every mode) or the lowest K_LOWEST modes by
# shift-invert Lanczos around SHIFT * kn / <m> (slightly negative: K has zero modes).
K_LOWEST = 200
SHIFT = -1e-6
