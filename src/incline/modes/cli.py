"""``incline modes`` (one static layer) and ``incline modes-aggregate`` (the seeds of one
(prep, alpha)); ``incline collect --modes`` puts the aggregates into the summary
(:func:`incline.collect.add_modes`)."""
from __future__ import annotations

from ..io import write_netcdf
from ..parameters import add_option
from . import defaults
from .spectrum import METHODS

_WILDCARDS = ("prep", "alpha", "seed")


def register(sub):
    p = sub.add_parser("modes", help="vibration modes of one static layer",
                       description="Spectrum of the dynamical matrix M^-1/2 K M^-1/2 of a "
                                   "static Layer's contact network, every contact sticking "
                                   "and with the quasi-sliding contacts sliding: omega^2, "
                                   "participation ratios, rotational fractions, D(omega), "
                                   "omega*, zero modes against the rigidity count, maps of "
                                   "the lowest modes (docs/modes.md).")
    p.add_argument("layer", help="Layer netCDF file (incline prepare), static")
    p.add_argument("--out", required=True, help="Modes netCDF file to write")
    p.add_argument("--method", dest="spectrum", choices=METHODS, default="full",
                   help="full: every mode (dense eigh); lowest: the K lowest by shift-invert "
                        "(default %(default)s)")
    p.add_argument("--k", type=int, default=defaults.K_LOWEST,
                   help="modes computed with --method lowest (default %(default)s)")
    add_option(p, "epsilon", default=defaults.EPSILON)
    p.add_argument("--n-maps", type=int, default=defaults.N_MAPS,
                   help="lowest non-zero modes whose displacement maps are written "
                        "(default %(default)s)")
    p.set_defaults(func=run_modes)

    a = sub.add_parser("modes-aggregate", help="aggregate Modes files of one (prep, alpha)",
                       description="Mean, standard deviation and count over the static "
                                   "layers of one (prep, alpha).")
    a.add_argument("modes", nargs="+", help="Modes netCDF files (incline modes)")
    a.add_argument("--out", required=True, help="aggregated netCDF file to write")
    a.set_defaults(func=run_aggregate)



def run_modes(args) -> int:
    from ..datasets import read
    from ..io import check_output
    from .analysis import analyse_layer
    check_output(args.out)
    ds = analyse_layer(read(args.layer, "Layer"), method=args.spectrum, k=args.k,
                       epsilon=args.epsilon, n_maps=args.n_maps)
    write_netcdf(ds, args.out, **{k: ds.attrs[k] for k in _WILDCARDS if k in ds.attrs})
    for r, rule in enumerate(ds["contact_rule"].values):
        print(f"{rule}: {ds.attrs['n_dof']} dofs, {int(ds['n_zero'][r])} zero and "
              f"{int(ds['n_negative'][r])} negative modes (rigidity count "
              f"{int(ds['maxwell_count'][r])}), omega* = {float(ds['omega_star'][r]):.4g} omega_0")
    return 0


def run_aggregate(args) -> int:
    from ..datasets import read
    from ..io import check_output
    from .analysis import aggregate
    check_output(args.out)
    ds = aggregate([read(path, "Modes") for path in args.modes])
    write_netcdf(ds, args.out, prep=ds.attrs["prep"], alpha=ds.attrs["alpha"])
    return 0


