"""The 2D DEM engine: polydisperse frictional discs, linear springs, Coulomb friction."""
