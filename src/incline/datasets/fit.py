"""Contract of the **Fit** dataset: the orthotropic elastic fit of one Profiles dataset,
built by :func:`incline.elastic.fit.fit_profiles`."""
from __future__ import annotations

KIND = "Fit"
VARIABLES = ("tau", "R", "T", "nu21")
ATTRS = ()

