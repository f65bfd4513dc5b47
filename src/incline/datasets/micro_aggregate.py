"""Contract of the **MicroAggregate** dataset: Micro datasets of one (prep, alpha) averaged
over seeds, built by :func:`incline.micro.aggregate.aggregate`."""
from __future__ import annotations

from .micro import VARIABLES as _MICRO

KIND = "MicroAggregate"
VARIABLES = _MICRO + ("Z_std", "Z_count")
ATTRS = ("prep", "alpha")

