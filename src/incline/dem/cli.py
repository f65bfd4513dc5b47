"""``incline`` subcommands of the DEM engine.

``incline export LAYER.nc --lammps DIR --xyz FILE``: hand a Layer (or a DEM state file) to
LAMMPS (data file + input script with the same contact model) and/or OVITO (extended XYZ).
See :mod:`incline.dem.export`.
"""
from __future__ import annotations

from ..parameters import PARAMETERS, add_option

PAIR_DEFAULT = "hooke/history"


def _export(args) -> int:
    from . import export
    if not args.lammps and not args.xyz:
        raise ValueError("nothing to export: give --lammps DIR and/or --xyz FILE")
    if not args.lammps and (args.pair is not None or args.steps is not None):
        raise ValueError("--pair and --steps are options of the LAMMPS export: give --lammps DIR")
    sim = export.as_simulation(args.layer)
    if args.lammps:
        out = export.write_lammps(sim, args.lammps, pair=args.pair or PAIR_DEFAULT,
                                  nsteps=PARAMETERS["steps"].default if args.steps is None
                                  else args.steps)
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
    p.add_argument("--pair", choices=("hooke/history", "granular"), default=None,
                   help="LAMMPS pair style: gran/hooke/history (damping per unit mass: "
                        "restitution varies with the pair's masses) or granular with Tsuji "
                        f"damping (exactly our damping); default {PAIR_DEFAULT}")
    add_option(p, "steps", metavar="N", default=None,
               help="steps the LAMMPS script runs (override with -var nsteps N; None: "
                    f"{PARAMETERS['steps'].default})")
    p.set_defaults(func=_export)
    return p
