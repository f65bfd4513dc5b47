"""Contract of the **Modes** dataset: the vibration modes of one static layer, built by
:func:`incline.modes.analysis.analyse_layer`."""
from __future__ import annotations

KIND = "Modes"
VARIABLES = ("omega_sq", "participation", "rotational_fraction", "dos", "n_zero")
ATTRS = ()
