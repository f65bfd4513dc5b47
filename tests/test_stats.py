"""incline.stats: the standard error of the mean used by the findings and the alpha_c study."""
import math

import numpy as np

from incline.stats import mean_se


def test_mean_se_is_the_sample_std_over_sqrt_n():
    m, se = mean_se([1.0, 2.0, 3.0])
    assert m == 2.0 and se == 1.0 / math.sqrt(3.0)      # std (ddof 1) = 1, n = 3
    rng = np.random.default_rng(0)
    x = rng.normal(5.0, 2.0, size=(40, 10))            # any shape: one sample
    m, se = mean_se(x)
    assert m == x.mean() and se == x.std(ddof=1) / math.sqrt(400)


def test_mean_se_of_too_small_samples_is_nan():
    assert all(math.isnan(v) for v in mean_se([]))
    m, se = mean_se([4.0])
    assert m == 4.0 and math.isnan(se)
