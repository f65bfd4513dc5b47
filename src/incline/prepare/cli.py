"""``incline prepare`` and ``incline alpha-c``."""
from __future__ import annotations

import dataclasses
import logging

from ..io import check_output
from ..parameters import add_option
from .settings import PrepareConfig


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
    prepare_to_file(cfg, args.out)
    return 0


def _alpha_c(args):
    from ..datasets import read
    from ..io import write_netcdf
    from .alpha_c import scan_from_files
    check_output(args.out)
    for path in args.layers:
        read(path, "Layer")
    ds = scan_from_files(args.layers)
    write_netcdf(ds, args.out)
    for prep in ds.prep.values:
        print(f"{prep}: alpha_c = {float(ds.alpha_c.sel(prep=prep)):.2f} deg, "
              f"width = {float(ds.transition_width.sel(prep=prep)):.2f} deg")
    return 0


def register(sub):
    p = sub.add_parser("prepare", help="prepare one layer (GG, RL or AV) at angle alpha")
    for name in ("prep", "alpha", "n_grains", "seed"):
        add_option(p, name, required=True)
    p.add_argument("--out", required=True, help="Layer file to write (netCDF)")
    _add_options(p)
    p.set_defaults(func=_prepare)
    q = sub.add_parser("alpha-c", help="static fraction vs alpha and alpha_c from layer files")
    q.add_argument("layers", nargs="+", help="Layer files of the scan")
    q.add_argument("--out", required=True, help="AlphaC file to write (netCDF)")
    q.set_defaults(func=_alpha_c)
