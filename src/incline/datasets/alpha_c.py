"""Contract of the **AlphaC** dataset: static fraction against alpha and alpha_c of each
preparation, built by :func:`incline.prepare.alpha_c.static_fraction`."""
from __future__ import annotations

KIND = "AlphaC"
VARIABLES = ("alpha_c", "transition_width", "static_fraction", "n_runs", "n_static")
ATTRS = ()

