"""Contract of the **Outcomes** dataset: one row per layer of the study, built by
:func:`incline.collect.layer_outcomes`."""
from __future__ import annotations

KIND = "Outcomes"
VARIABLES = ("layer_prep", "layer_alpha", "layer_seed", "layer_outcome", "layer_file")
ATTRS = ("n_static", "n_flowing")

