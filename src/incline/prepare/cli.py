"""``incline prepare`` and ``incline alpha-c``."""
from __future__ import annotations

import dataclasses
import logging

from .settings import PREPS, PrepareConfig


def _add_options(p):
    for f in dataclasses.fields(PrepareConfig):
        if f.name in ("prep", "alpha", "n_grains", "seed"):
            continue
        typ = type(f.default) if f.default is not None else float
        p.add_argument("--" + f.name.replace("_", "-"), dest=f.name, type=typ, default=f.default,
                       help=f"(default {f.default})")


def _prepare(args):
    from .api import prepare_to_file
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s %(message)s")
    kw = {f.name: getattr(args, f.name) for f in dataclasses.fields(PrepareConfig)}
    cfg = PrepareConfig(**kw)
    cfg.validate()
    prepare_to_file(cfg, args.out)
    return 0


def _alpha_c(args):
    from ..io import write_netcdf
    from .alpha_c import scan_from_files
    ds = scan_from_files(args.layers)
    write_netcdf(ds, args.out)
    for prep in ds.prep.values:
        print(f"{prep}: alpha_c = {float(ds.alpha_c.sel(prep=prep)):.2f} deg, "
              f"width = {float(ds.transition_width.sel(prep=prep)):.2f} deg")
    return 0


def register(sub):
    p = sub.add_parser("prepare", help="prepare one layer (GG, RL or AV) at angle alpha")
    p.add_argument("--prep", required=True, choices=PREPS)
    p.add_argument("--alpha", required=True, type=float, help="substrate tilt, degrees [0, 45)")
    p.add_argument("--n-grains", dest="n_grains", required=True, type=int)
    p.add_argument("--seed", required=True, type=int)
    p.add_argument("--out", required=True)
    _add_options(p)
    p.set_defaults(func=_prepare)
    q = sub.add_parser("alpha-c", help="static fraction vs alpha and alpha_c from layer files")
    q.add_argument("layers", nargs="+")
    q.add_argument("--out", required=True)
    q.set_defaults(func=_alpha_c)
