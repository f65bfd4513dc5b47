"""Contract of the **Response** dataset: the per-load bottom profiles of one layer (or one
batch of its loads), built by :func:`incline.response.api.respond`."""
from __future__ import annotations

KIND = "Response"
VARIABLES = ("sigma", "load_grain", "load_t", "load_depth")
ATTRS = ("method", "outcome", "h", "L", "depth", "F0", "n_loads")


def validate(ds) -> None:
    """``n_loads`` equals the length of the load dimension."""
    n = ds.sizes.get("load", 0)
    if int(ds.attrs["n_loads"]) != n:
        raise ValueError(f"n_loads = {ds.attrs['n_loads']} but the file holds {n} loads")
