"""Small statistics shared by the datasets' summaries."""
from __future__ import annotations

import math

import numpy as np


def mean_se(values) -> tuple[float, float]:
    """(mean, standard error of the mean: sample std (ddof 1) / sqrt(n)) of ``values``;
    NaN for an empty sample, and a NaN standard error for a single value."""
    v = np.asarray(values, float).ravel()
    if v.size == 0:
        return math.nan, math.nan
    se = float(v.std(ddof=1) / math.sqrt(v.size)) if v.size > 1 else math.nan
    return float(v.mean()), se
