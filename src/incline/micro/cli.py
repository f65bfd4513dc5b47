"""``incline micro`` (one layer) and ``incline micro-aggregate`` (the seeds of one
(prep, alpha))."""
from __future__ import annotations

from ..datasets import file_kind, read
from ..io import check_output, write_netcdf
from ..parameters import add_option
from . import defaults

_WILDCARDS = ("prep", "alpha", "seed")


def register(sub):
    p = sub.add_parser("micro", help="microscopic analysis of one static layer",
                       description="Coordination, packing fraction, mobilisation, quasi-sliding "
                                   "contacts, redundancy and contact angles of one Layer file.")
    p.add_argument("layer", help="Layer netCDF file (incline prepare)")
    p.add_argument("--out", required=True, help="Micro netCDF file to write")
    add_option(p, "bands", nargs=2, metavar=("BOTTOM", "TOP"),
               default=(defaults.BAND_BOTTOM, defaults.BAND_TOP),
               help="bulk bands in <d> above the substrate and below the free surface")
    add_option(p, "epsilon", default=defaults.EPSILON)
    add_option(p, "profile_bins", default=defaults.PROFILE_BINS)
    add_option(p, "mobilisation_bins", default=defaults.MOBILISATION_BINS)
    add_option(p, "psi_bins", default=defaults.PSI_BINS)
    add_option(p, "order", default=defaults.FOURIER_ORDER)
    add_option(p, "own_weight_tol", default=defaults.OWN_WEIGHT_TOL,
               help="a grain carries only its own weight when the load pushed onto it along "
                    "gravity is at most this fraction of its weight")
    p.add_argument("--allow-flowing", action="store_true",
                   help="for a flowing layer, write an all-NaN placeholder (counted by "
                        "micro-aggregate) instead of refusing it")
    p.set_defaults(func=run_micro)

    a = sub.add_parser("micro-aggregate", help="aggregate Micro files of one (prep, alpha)",
                       description="Mean, standard deviation and count over seeds; flowing "
                                   "layers are counted, not averaged.")
    a.add_argument("micro", nargs="+", help="Micro netCDF files (or Layer files of flowing layers)")
    a.add_argument("--out", required=True, help="aggregated netCDF file to write")
    a.set_defaults(func=run_aggregate)


def run_micro(args) -> int:
    from .analysis import analyse_layer, flowing_placeholder
    check_output(args.out)
    layer = read(args.layer, "Layer")
    params = dict(band_bottom=args.bands[0], band_top=args.bands[1], epsilon=args.epsilon,
                  profile_bins=args.profile_bins, mobilisation_bins=args.mobilisation_bins,
                  psi_bins=args.psi_bins, order=args.order, own_weight_tol=args.own_weight_tol)
    if args.allow_flowing and layer.attrs.get("outcome") != "static":
        ds = flowing_placeholder(layer, **params)
    else:
        ds = analyse_layer(layer, **params)
    write_netcdf(ds, args.out, **{k: ds.attrs[k] for k in _WILDCARDS if k in ds.attrs})
    return 0


def run_aggregate(args) -> int:
    from .aggregate import aggregate
    check_output(args.out)
    ds = aggregate([read_micro_or_layer(path) for path in args.micro])
    write_netcdf(ds, args.out, prep=ds.attrs["prep"], alpha=ds.attrs["alpha"])
    return 0


def read_micro_or_layer(path):
    """A Micro file, or the Layer file of a flowing layer (counted by the aggregation)."""
    return read(path, "Layer" if file_kind(path) == "Layer" else "Micro")
