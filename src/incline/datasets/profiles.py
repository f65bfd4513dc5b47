"""Contract of the **Profiles** dataset: mean bottom profiles of one (prep, alpha), built by
:func:`incline.response.profiles.reduce_profiles`."""
from __future__ import annotations

KIND = "Profiles"
VARIABLES = ("sigma", "sigma_std")
ATTRS = ("depth", "n_loads")

