"""Contract of the **ElasticDirectAggregate** dataset: the direct elastic tensor of the static
layers of one (prep, alpha), with bootstrap errors over layers, built by
:func:`incline.homogenise.direct.aggregate`."""
from __future__ import annotations

KIND = "ElasticDirectAggregate"
VARIABLES = ("C", "tau", "tau_layer", "tau_stderr", "R", "T", "nu21")
ATTRS = ()
