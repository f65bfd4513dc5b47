"""``incline respond`` and ``incline profiles``: thin calls into :mod:`incline.response`."""
from __future__ import annotations

from ..parameters import add_option
from .loads import LOAD_DEPTH_MAX, LOAD_DEPTH_MIN
from .methods import METHODS


# options that only one method reads: given with another method they are refused
METHOD_OPTIONS = {"store_forces": "linear", "slip_iterations": "linear",
                  "baseline": "dynamic", "ramp_time": "dynamic"}
_UNSET = {"store_forces": False, "slip_iterations": 0, "baseline": None, "ramp_time": None}


def respond_kwargs(args) -> dict:
    """The keywords of :func:`incline.response.api.respond` that the options give. Refused
    (InputError): an empty load-depth band, and an option of one method (METHOD_OPTIONS)
    given with another."""
    from ..errors import InputError
    lo, hi = args.load_depth
    if not lo <= hi:
        raise InputError(f"--load-depth {lo:g} {hi:g}: MIN must not exceed MAX")
    for name, method in METHOD_OPTIONS.items():
        if getattr(args, name) != _UNSET[name] and args.method != method:
            raise InputError(f"--{name.replace('_', '-')} is an option of --method {method}, "
                             f"not of --method {args.method}")
    kw = dict(method=args.method, seed=args.seed, w=args.w, F0=args.F0, strip_b=args.strip,
              store_forces=args.store_forces, slip_iterations=args.slip_iterations,
              dynamic_baseline=args.baseline or "relaxed", load_depth_min=lo,
              load_depth_max=hi, surface_tol=args.surface_tol)
    if args.ramp_time is not None:
        kw["ramp_time"] = args.ramp_time
    return kw


def _respond(args):
    from ..datasets import read
    from ..io import check_output, write_netcdf
    from .api import respond
    kw = respond_kwargs(args)
    check_output(args.out)
    layer = read(args.layer, "Layer")
    out = respond(layer, args.theta, args.loads, **kw)
    wild = {k: layer.attrs[k] for k in ("prep", "alpha", "seed") if k in layer.attrs}
    write_netcdf(out, args.out, config=vars_config(args), **wild)
    return 0


def _profiles(args):
    from ..datasets import read
    from ..io import check_output, write_netcdf
    from .profiles import reduce_profiles
    check_output(args.out)
    dsets = [read(p, "Response") for p in args.responses]
    out = reduce_profiles(dsets)
    wild = {k: out.attrs[k] for k in ("prep", "alpha") if k in out.attrs}
    write_netcdf(out, args.out, config={"responses": [str(p) for p in args.responses]}, **wild)
    return 0


def vars_config(args) -> dict:
    """The options that shaped a response file (hashed into its provenance)."""
    return {k: v for k, v in vars(args).items()
            if k not in ("func", "command", "out", "layer", "debug")}


def register(sub):
    p = sub.add_parser("respond", help="overload response of one static layer: per-load bottom profiles")
    p.add_argument("layer", help="Layer dataset (netCDF) written by incline prepare")
    add_option(p, "theta", nargs="+", default=[0.0, -60.0, 60.0],
               help="overload angles from +n, degrees")
    add_option(p, "loads")
    add_option(p, "load_depth", nargs=2, default=[LOAD_DEPTH_MIN, LOAD_DEPTH_MAX],
               metavar=("MIN", "MAX"),
               help="band of the load grains' top below the local surface, <d>")
    add_option(p, "surface_tol",
               help="load grains in the top layer instead: top within this of the highest "
                    "top of their bin, <d> (the former rule; e.g. 0.5)")
    add_option(p, "method", choices=METHODS,
               help="linear: one solve, the infinitesimal-load response; incremental: the "
                    "quasi-static Coulomb path to F0 (contacts reach the cone, stick "
                    "again, open), the DEM's slowly loaded response; dynamic: the DEM "
                    "relaxation with the load applied at once (the paper's method)")
    add_option(p, "seed", default=None, help="seed of the load choice (None: the layer's)")
    add_option(p, "w", help="coarse-graining length, <d> (Gaussian exp(-r^2/w^2))")
    add_option(p, "F0", help="overload, <m> g")
    add_option(p, "strip", help="thickness of the bottom strip, <d>")
    p.add_argument("--store-forces", action="store_true",
                   help="also store the per-contact force changes (linear method)")
    add_option(p, "slip_iterations",
               help="linear method: Coulomb active-set correction with at most this many "
                    "re-solves per load and angle (0: the plain linear response)")
    add_option(p, "baseline", default=None,
               help="dynamic method: subtract the static layer, or the layer relaxed once "
                    "more without load (None: relaxed)")
    add_option(p, "ramp_time",
               help="dynamic method: the overload grows in equal steps over this simulated "
                    "time before the relaxation, sqrt(<d>/g) (None: "
                    "incline.response.dynamic.RAMP_TIME; 0: applied at once)")
    p.add_argument("--out", required=True, help="output netCDF")
    p.set_defaults(func=_respond)

    q = sub.add_parser("profiles", help="ensemble of per-load profiles -> Profiles dataset")
    q.add_argument("responses", nargs="+", help="response files of one (prep, alpha)")
    q.add_argument("--out", required=True, help="output netCDF")
    q.set_defaults(func=_profiles)
