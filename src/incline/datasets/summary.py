"""Contract of the **Summary** dataset (summary.nc), the one file the figures and table 1
read, built by :func:`incline.collect.collect`."""
from __future__ import annotations

KIND = "Summary"
VARIABLES = ("layer_outcome", "in_design")
ATTRS = ("n_layers_static", "n_layers_flowing")

