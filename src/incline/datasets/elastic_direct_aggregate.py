"""Contract of the **ElasticDirectAggregate** dataset: the direct elastic tensor of the static
layers of one (prep, alpha), with bootstrap errors over layers, built by
:func:`incline.homogenise.direct.aggregate`."""
from __future__ import annotations

KIND = "ElasticDirectAggregate"
VARIABLES = ("tau", "tau_stderr", "R", "T", "nu21", "G_over_E1", "E2_over_E1")   # C and the per-layer values only when a layer was usable
ATTRS = ("n_layers",)
