"""Contract of the **ElasticDirect** dataset: the elastic tensor of one static layer measured
from its tangent stiffness, built by :func:`incline.homogenise.direct.layer_dataset`."""
from __future__ import annotations

KIND = "ElasticDirect"
VARIABLES = ("C", "tau", "R", "T", "nu21", "asymmetry", "coupling")
ATTRS = ()
