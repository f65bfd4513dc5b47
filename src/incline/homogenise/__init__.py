"""The elastic tensor of a static layer measured directly from its tangent stiffness.

- :mod:`.tangent` homogeneous strain on a bulk window, affine boundary, relaxed inside,
  Love-Weber stress: the stiffness ``C`` in the (n, t) frame.
- :mod:`.direct` the per-layer and per-(prep, alpha) datasets (``incline elastic-direct``,
  ``incline elastic-direct-aggregate``).
- :mod:`.lattice` rhombic lattice layers of known orientation and closed-form tensor.

Uses :class:`incline.response.linear.LinearResponse` read-only; ``incline.elastic`` does
not import this package.
"""
