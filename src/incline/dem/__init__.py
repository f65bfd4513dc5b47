"""The 2D DEM engine: polydisperse frictional discs, linear springs, Coulomb friction.

Modules: ``engine`` (the Simulation and its public operations, the static criterion),
``deposit`` (a packing held as arrays, sub-regions cut from it), ``params`` (the contact
model), ``grains`` (sizes, masses, substrate), ``state`` (state and Layer files),
``export`` (LAMMPS, OVITO). docs/dem.md lists the public operations.
"""
