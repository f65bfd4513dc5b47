"""Contract of the **Summary** dataset (summary.nc), the one file the figures and table 1
read, built by :func:`incline.collect.collect`."""
from __future__ import annotations

KIND = "Summary"
VARIABLES = ("layer_outcome",)   # the outcome of every layer of the design (prep, alpha, seed)
ATTRS = ()

