"""``incline elastic-direct LAYER.nc --out X.nc`` (the direct elastic tensor of one layer)
and ``incline elastic-direct-aggregate X1.nc ... --out Y.nc`` (per prep and alpha)."""
from __future__ import annotations

from ..parameters import add_option
from .direct import N_BOOT
from .tangent import MARGIN, WINDOW


def _direct(args):
    from ..datasets import read
    from ..io import check_output, write_netcdf
    from .direct import layer_dataset
    check_output(args.out)
    layer = read(args.layer, "Layer")
    out = layer_dataset(layer, window=tuple(args.window), margin=args.margin)
    wild = {k: layer.attrs[k] for k in ("prep", "alpha", "seed") if k in layer.attrs}
    write_netcdf(out, args.out, config={"window": list(args.window), "margin": args.margin},
                 **wild)
    if out.attrs["direct_status"] != "ok":
        print(f"no direct tensor ({out.attrs['direct_status']}: h = {layer.attrs.get('h')}, "
              f"window {list(args.window)}, margin {args.margin}) -> {args.out}")
        return 0
    print(f"tau = {float(out['tau']):.1f} deg, E2/E1 = {float(out['E2_over_E1']):.3f}, "
          f"G/E1 = {float(out['G_over_E1']):.3f}, En/Et = {float(out['En_over_Et']):.3f} -> {args.out}")
    return 0


def _aggregate(args):
    from ..datasets import read
    from ..io import check_output, write_netcdf
    from .direct import aggregate
    check_output(args.out)
    out = aggregate([read(p, "ElasticDirect") for p in args.inputs], n_boot=args.n_boot,
                    seed=args.boot_seed)
    wild = {k: out.attrs[k] for k in ("prep", "alpha") if k in out.attrs}
    write_netcdf(out, args.out, config={"inputs": [str(p) for p in args.inputs],
                                        "n_boot": args.n_boot, "boot_seed": args.boot_seed}, **wild)
    return 0


def register(sub):
    p = sub.add_parser("elastic-direct", help="elastic tensor of one static layer from its "
                                              "tangent stiffness (bulk window, affine boundary)")
    p.add_argument("layer", help="Layer dataset (netCDF) written by incline prepare")
    p.add_argument("--window", type=float, nargs=2, default=list(WINDOW), metavar=("TOP", "BOTTOM"),
                   help=f"relaxed band, depth / h (default {WINDOW[0]} {WINDOW[1]})")
    p.add_argument("--margin", type=float, default=MARGIN,
                   help=f"<d> between the relaxed and the measured band (default {MARGIN})")
    p.add_argument("--out", required=True, help="output netCDF")
    p.set_defaults(func=_direct)
    a = sub.add_parser("elastic-direct-aggregate", help="direct elastic tensors of one "
                                                        "(prep, alpha): mean and bootstrap over layers")
    a.add_argument("inputs", nargs="+", help="per-layer files of incline elastic-direct")
    add_option(a, "n_boot", default=N_BOOT)
    add_option(a, "boot_seed")
    a.add_argument("--out", required=True, help="output netCDF")
    a.set_defaults(func=_aggregate)
    return a
