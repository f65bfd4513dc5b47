"""Contract of the **ModesAggregate** dataset: the vibration-mode quantities of the static
layers of one (prep, alpha), mean and spread over seeds, built by
:func:`incline.modes.analysis.aggregate`."""
from __future__ import annotations

KIND = "ModesAggregate"
VARIABLES = ("dos", "dos_std", "omega_star", "omega_star_std", "n_zero", "n_zero_std")
ATTRS = ()
