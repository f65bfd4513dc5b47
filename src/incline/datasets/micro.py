"""Contract of the **Micro** dataset: the microscopic analysis of one layer, built by
:func:`incline.micro.analysis.analyse_layer` (or, all NaN, ``flowing_placeholder``)."""
from __future__ import annotations

KIND = "Micro"
VARIABLES = ("Z", "Z_star", "phi", "mobilisation_pdf", "P_psi")
ATTRS = ("outcome",)

