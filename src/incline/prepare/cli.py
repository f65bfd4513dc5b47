"""``incline prepare`` and ``incline alpha-c``."""
from __future__ import annotations

import dataclasses
import logging

from ..io import check_output
from ..parameters import add_option
from .settings import PREPS, PrepareConfig


def _add_options(p):
    """One option per PrepareConfig field, type, range and help from the parameter table
    (the dataclass default is the option's default)."""
    for f in dataclasses.fields(PrepareConfig):
        if f.name in ("prep", "alpha", "n_grains", "seed"):
            continue
        add_option(p, f.name, default=f.default)


def _prepare(args):
    from .api import prepare_to_file
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s %(message)s")
    kw = {f.name: getattr(args, f.name) for f in dataclasses.fields(PrepareConfig)}
    cfg = PrepareConfig(**kw)
    cfg.validate()
    check_output(args.out)
    prepare_to_file(cfg, args.out, av_flow_store=args.av_flow_store)
    return 0


def _alpha_c(args):
    from ..datasets import read
    from ..io import read_netcdf, write_netcdf
    from .alpha_c import scan_from_files
    check_output(args.out)
    for path in args.layers:
        read(path, "Layer")
    ds = scan_from_files(args.layers)
    first = read_netcdf(args.layers[0])  # the thickness alpha_c was measured at
    ds.attrs.update(scan_n_grains=int(first.attrs["n_grains"]),
                    scan_aspect=float(first.attrs["prep_aspect"]))
    if args.state:  # the adaptive scan's last round: how it ended
        import json
        with open(args.state) as fh:
            state = json.load(fh)
        ds.attrs.update(scan_status=state["status"], scan_rounds=state["round"] + 1,
                        scan_widened="; ".join(state["widened"]) or "no")
        print(f"scan: {state['status']} after {state['round'] + 1} round(s); widened: "
              f"{ds.attrs['scan_widened']}")
    write_netcdf(ds, args.out)
    for prep in ds.prep.values:
        print(f"{prep}: alpha_c = {float(ds.alpha_c.sel(prep=prep)):.2f} deg, "
              f"width = {float(ds.transition_width.sel(prep=prep)):.2f} deg")
    return 0


def _alpha_c_round(args):
    import json

    from ..datasets import read_attrs
    from ..errors import InputError
    from .alpha_c import scan_round
    previous = None
    if args.previous:
        with open(args.previous) as fh:
            previous = json.load(fh)
    rows = []
    for path in args.layers:
        a = read_attrs(path, "Layer")
        if a["prep"] != args.prep:
            raise InputError(f"{path}: a layer of {a['prep']}, not {args.prep}")
        rows.append((a["alpha"], a["seed"], a["outcome"]))
    state = scan_round(previous, rows, prep=args.prep, round_index=args.round,
                       resolution=args.resolution, grid=args.grid, max_alpha=args.max_alpha,
                       max_rounds=args.max_rounds)
    with open(args.out, "w") as fh:
        json.dump(state, fh, indent=1)
    print(f"{args.prep} round {args.round}: {state['status']}, alpha_c = {state['alpha_c']}, "
          f"next angles {state['next']}" + "".join(f"; widened {w}" for w in state["widened"]))
    return 0


def register(sub):
    p = sub.add_parser("prepare", help="prepare one layer (GG, RL or AV) at angle alpha")
    for name in ("prep", "alpha", "n_grains", "seed"):
        add_option(p, name, required=True)
    p.add_argument("--out", required=True, help="Layer file to write (netCDF)")
    p.add_argument("--av-flow-store", metavar="DIR", default=None,
                   help="AV only: share the flow stage with the layers of the same seed and "
                        "settings at other angles through this directory (computed once, "
                        "the same layer bit for bit; incline.prepare.flow_store); GG and RL "
                        "ignore it")
    _add_options(p)
    p.set_defaults(func=_prepare)
    q = sub.add_parser("alpha-c", help="static fraction vs alpha and alpha_c from layer files")
    q.add_argument("layers", nargs="+", help="Layer files of the scan")
    q.add_argument("--out", required=True, help="AlphaC file to write (netCDF)")
    q.add_argument("--state", help="the adaptive scan's last round (incline alpha-c-round): "
                   "its status and widenings are recorded as attributes")
    q.set_defaults(func=_alpha_c)
    r = sub.add_parser("alpha-c-round", help="one round of the adaptive alpha_c scan: the "
                       "outcomes so far and the next round's angles (JSON)")
    r.add_argument("layers", nargs="*", help="this round's layers (one preparation)")
    r.add_argument("--prep", required=True, choices=PREPS)
    r.add_argument("--round", required=True, type=int, help="round index, from 0")
    r.add_argument("--previous", help="the state after the round before (none for round 0)")
    r.add_argument("--resolution", required=True, type=float,
                   help="bisect until the crossing is bracketed this closely, degrees")
    r.add_argument("--grid", required=True, type=float, help="angles snapped to multiples, degrees")
    r.add_argument("--max-alpha", type=float, default=45.0, help="widen up to below this, degrees")
    r.add_argument("--max-rounds", type=int, default=8)
    r.add_argument("--out", required=True)
    r.set_defaults(func=_alpha_c_round)
