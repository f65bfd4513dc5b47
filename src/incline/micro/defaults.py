"""Defaults and tolerances of the microscopic analysis (``incline.micro``), in one place.

Lengths in units of the mean diameter ``<d>`` (docs/conventions.md). Each default is a keyword
argument of :func:`incline.micro.analyse_layer` and an option of ``incline micro``;
``docs/micro.md`` says why each value was chosen.
"""
from incline.config import QUASI_SLIDING_EPS, STATIC_FORCE_TOL

# Bulk of the layer: grains (by centre) and contacts (by contact point) whose height lies
# between y_base + BAND_BOTTOM and y_surface - BAND_TOP. Three diameters at each end: the
# rough substrate layers the packing over a few diameters, and the free surface (defined on
# bins of 2 <d>, so grains stand up to about one diameter above it) lowers Z over two to
# three diameters. To be checked against the profiles of real layers (docs/micro.md).
BAND_BOTTOM = 3.0
BAND_TOP = 3.0

# Quasi-sliding contacts: mobilisation |ft| / (mu fn) >= 1 - EPSILON.
EPSILON = QUASI_SLIDING_EPS

# A contact whose mobilisation exceeds 1 + MOBILISATION_TOL breaks the Coulomb condition by
# more than the static tolerance of the preparation: the layer is refused.
MOBILISATION_TOL = STATIC_FORCE_TOL

# A mobile grain "carries only its own weight" when the part of its contact forces that
# pushes it along gravity adds up to at most OWN_WEIGHT_TOL times its weight.
OWN_WEIGHT_TOL = 0.01

# Histograms and profiles.
PROFILE_BINS = 20            # depth bins on n / h in [0, 1]
MOBILISATION_BINS = 20       # bins of the mobilisation PDF on [0, 1]
PSI_BINS = 36                # bins of P(psi) on [0, 180), centred on 0, 180/PSI_BINS, ...
FOURIER_ORDER = 4            # highest multiple k of psi in the fit (even k only: 2, 4)
PSI_FIT_POINTS = 360         # points of the fitted curve on [0, 180)

# Sanity check of the contact list: the stored normal and the nearest-image branch vector
# from the positions must agree within this angle (degrees).
NORMAL_CHECK_DEG = 1.0
