"""``incline`` subcommands of the DEM engine.

``incline export LAYER.nc --lammps DIR --xyz FILE``: hand a Layer (or a DEM state file) to
LAMMPS (data file + input script with the same contact model) and/or OVITO (extended XYZ).
See :mod:`incline.dem.export`.
"""
from __future__ import annotations


def _export(args) -> int:
    from . import export
    if not args.lammps and not args.xyz:
        raise ValueError("nothing to export: give --lammps DIR and/or --xyz FILE")
    sim = export.as_simulation(args.layer)
    if args.lammps:
        out = export.write_lammps(sim, args.lammps, pair=args.pair, nsteps=args.steps)
        print(f"LAMMPS: {out['data']} and {out['script']} "
              f"(run: cd {args.lammps} && lmp -in {export.SCRIPT_NAME})")
    if args.xyz:
        print(f"extended XYZ: {export.write_xyz(sim, args.xyz)}")
    return 0


def register(sub):
    p = sub.add_parser("export", help="export a layer to LAMMPS and/or extended XYZ (OVITO)",
                       description=__doc__.splitlines()[2])
    p.add_argument("layer", metavar="LAYER.nc", help="a Layer dataset or a DEM state file")
    p.add_argument("--lammps", metavar="DIR", help="write layer.data and in.incline into DIR")
    p.add_argument("--xyz", metavar="FILE", help="write an extended XYZ file for OVITO")
    p.add_argument("--pair", choices=("hooke/history", "granular"), default="hooke/history",
                   help="LAMMPS pair style: gran/hooke/history (damping per unit mass: "
                        "restitution varies with the pair's masses) or granular with Tsuji "
                        "damping (exactly our damping); default %(default)s")
    p.add_argument("--steps", type=int, default=100000, metavar="N",
                   help="steps the LAMMPS script runs (override with -var nsteps N)")
    p.set_defaults(func=_export)
    return p
