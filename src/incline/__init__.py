"""incline: a reproducible DEM study of inclined frictional granular layers.

Units, frames and signs follow docs/conventions.md (reduced units <d> = <m> = g = 1,
x downhill along the substrate, y up; analysis frame t = x, n = depth into the layer).
"""

__version__ = "0.1.0"
