"""``incline respond`` and ``incline profiles``: thin calls into :mod:`incline.response`."""
from __future__ import annotations

from ..config import COARSE_GRAINING_W, F0
from .loads import DEFAULT_N_LOADS, LOAD_DEPTH_MAX, LOAD_DEPTH_MIN
from .methods import METHODS
from .profiles import STRIP_B


def _respond(args):
    from ..io import read_netcdf, write_netcdf
    from .api import respond
    layer = read_netcdf(args.layer)
    out = respond(layer, args.theta, args.loads, method=args.method, seed=args.seed, w=args.w,
                  F0=args.F0, strip_b=args.strip, store_forces=args.store_forces,
                  slip_iterations=args.slip_iterations, dynamic_baseline=args.baseline,
                  load_depth_min=args.load_depth[0], load_depth_max=args.load_depth[1],
                  surface_tol=args.surface_tol,
                  **({} if args.ramp_time is None else {"ramp_time": args.ramp_time}))
    wild = {k: layer.attrs[k] for k in ("prep", "alpha", "seed") if k in layer.attrs}
    write_netcdf(out, args.out, config=vars_config(args), **wild)
    return 0


def _profiles(args):
    from ..io import read_netcdf, write_netcdf
    from .profiles import reduce_profiles
    dsets = [read_netcdf(p) for p in args.responses]
    out = reduce_profiles(dsets)
    wild = {k: out.attrs[k] for k in ("prep", "alpha") if k in out.attrs}
    write_netcdf(out, args.out, config={"responses": [str(p) for p in args.responses]}, **wild)
    return 0


def vars_config(args) -> dict:
    """The options that shaped a response file (hashed into its provenance)."""
    return {k: v for k, v in vars(args).items() if k not in ("func", "command", "out", "layer")}


def register(sub):
    p = sub.add_parser("respond", help="overload response of one static layer: per-load bottom profiles")
    p.add_argument("layer", help="Layer dataset (netCDF) written by incline prepare")
    p.add_argument("--theta", type=float, nargs="+", default=[0.0, -60.0, 60.0],
                   help="overload angles from +n, degrees (default: 0 -60 60)")
    p.add_argument("--loads", type=int, default=DEFAULT_N_LOADS,
                   help=f"number of load points (default {DEFAULT_N_LOADS})")
    p.add_argument("--load-depth", type=float, nargs=2, default=[LOAD_DEPTH_MIN, LOAD_DEPTH_MAX],
                   metavar=("MIN", "MAX"),
                   help="band of the load grains' top below the local surface, <d> "
                        f"(default {LOAD_DEPTH_MIN:g} {LOAD_DEPTH_MAX:g})")
    p.add_argument("--surface-tol", type=float, default=None,
                   help="load grains in the top layer instead: top within this of the highest "
                        "top of their bin, <d> (the former rule; e.g. 0.5)")
    p.add_argument("--method", choices=METHODS, default="linear",
                   help="linear: one solve, the infinitesimal-load response; incremental: the "
                        "quasi-static Coulomb path to F0 (contacts reach the cone, stick "
                        "again, open), the DEM's slowly loaded response; dynamic: the DEM "
                        "relaxation with the load applied at once (the paper's method)")
    p.add_argument("--seed", type=int, default=None, help="seed of the load choice (default: the layer's)")
    p.add_argument("--w", type=float, default=COARSE_GRAINING_W,
                   help=f"coarse-graining length, <d> (Gaussian exp(-r^2/w^2); default {COARSE_GRAINING_W})")
    p.add_argument("--F0", type=float, default=F0, help=f"overload, <m> g (default {F0})")
    p.add_argument("--strip", type=float, default=STRIP_B,
                   help=f"thickness of the bottom strip, <d> (default {STRIP_B})")
    p.add_argument("--store-forces", action="store_true",
                   help="also store the per-contact force changes (linear method)")
    p.add_argument("--slip-iterations", type=int, default=0,
                   help="linear method: Coulomb active-set correction with at most this many "
                        "re-solves per load and angle (default 0: the plain linear response)")
    p.add_argument("--baseline", choices=["static", "relaxed"], default="relaxed",
                   help="dynamic method: subtract the static layer, or the layer relaxed once "
                        "more without load (default relaxed)")
    p.add_argument("--ramp-time", type=float, default=None,
                   help="dynamic method: the overload grows in equal steps over this simulated "
                        "time before the relaxation, sqrt(<d>/g) (default: "
                        "incline.response.dynamic.RAMP_TIME; 0: applied at once)")
    p.add_argument("--out", required=True, help="output netCDF")
    p.set_defaults(func=_respond)

    q = sub.add_parser("profiles", help="ensemble of per-load profiles -> Profiles dataset")
    q.add_argument("responses", nargs="+", help="response files of one (prep, alpha)")
    q.add_argument("--out", required=True, help="output netCDF")
    q.set_defaults(func=_profiles)
