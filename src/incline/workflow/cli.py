"""``incline`` subcommands of the workflow's own steps: ``outcomes`` (the table of the layers'
outcomes), ``respond-batch`` (``incline respond`` restricted to one batch of a layer's load
points), ``collect`` (everything into summary.nc), ``figures`` and ``table`` (the paper's
figures and table 1 from summary.nc alone), ``resources`` (the rules' cost models fitted to
their benchmark files, :mod:`incline.workflow.resources`)."""
from __future__ import annotations

import argparse
import logging
from pathlib import Path

from ..parameters import add_option

log = logging.getLogger("incline.workflow")


def _outcomes(args) -> int:
    from ..collect import layer_outcomes
    from ..datasets import read_attrs
    from ..io import check_output, write_netcdf
    check_output(args.out)
    for path in args.layers:
        read_attrs(path, "Layer")
    ds = layer_outcomes(args.layers)
    write_netcdf(ds, args.out)
    print(f"{ds.attrs['n_static']} static and {ds.attrs['n_flowing']} flowing layers")
    return 0


def _respond_batch(args) -> int:
    """Load points ``batch * batch_size`` to ``(batch + 1) * batch_size - 1`` of the layer's
    ``--loads`` load points (the same choice as ``incline respond --loads``)."""
    from ..datasets import read
    from ..io import check_output, write_netcdf
    from ..response.api import respond
    from ..response.cli import respond_kwargs, vars_config
    from ..response.loads import choose_load_grains
    kw = respond_kwargs(args)
    check_output(args.out)
    layer = read(args.layer, "Layer")
    depth = dict(depth_min=kw["load_depth_min"], depth_max=kw["load_depth_max"],
                 surface_tol=kw["surface_tol"])
    if layer.attrs.get("outcome") == "static":
        seed = int(layer.attrs.get("seed", 0) if args.seed is None else args.seed)
        grains = choose_load_grains(layer, args.loads, seed, **depth)
        part = grains[args.batch * args.batch_size:(args.batch + 1) * args.batch_size]
        if part.size:
            out = respond(layer, args.theta, args.loads, load_grains=part, **kw)
        else:   # fewer load points than batches: an empty batch, same variables and attributes
            out = respond(layer, args.theta, args.loads, load_grains=grains[:1], **kw)
            out = out.isel(load=slice(0, 0))
            out.attrs["n_loads"] = 0
        out.attrs["load_batch"] = int(args.batch)
        out.attrs["load_batch_size"] = int(args.batch_size)
        print(f"{part.size} loads (batch {args.batch}) of {grains.size}")
    else:
        out = respond(layer, args.theta, args.loads, **kw)
        print(f"layer outcome {layer.attrs.get('outcome')!r}: no load")
    wild = {k: layer.attrs[k] for k in ("prep", "alpha", "seed") if k in layer.attrs}
    cfg = {k: v for k, v in vars_config(args).items() if k != "batch"}
    write_netcdf(out, args.out, config=cfg, load_batch=int(args.batch), **wild)
    return 0


def _collect(args) -> int:
    from ..collect import collect
    from ..datasets import read
    from ..io import check_output, read_netcdf, write_netcdf
    check_output(args.out)
    inputs = [(args.outcomes, "Outcomes")] + [(p, "Profiles") for p in args.profiles] + \
        [(p, ("Fit", "ElasticDirectAggregate")) for p in args.fits] + \
        [(p, "MicroAggregate") for p in args.micro] + [(p, "AlphaC") for p in args.alpha_c] + \
        [(p, "ModesAggregate") for p in args.modes]
    for pair in (args.snapshot, args.sliding):
        if pair:
            inputs += [(pair[0], "Layer"), (pair[1], "Micro")]
    for path, kind in inputs:
        read(path, kind)
    ds = collect(args.outcomes, profiles=args.profiles, fits=args.fits, micro=args.micro,
                 alpha_c=args.alpha_c, snapshot=args.snapshot, sliding=args.sliding,
                 preps=args.preps, scale=args.scale)
    if args.modes:
        from ..collect import add_modes
        ds = add_modes(ds, [read_netcdf(p) for p in args.modes])
    write_netcdf(ds, args.out, config=vars(args) | {"func": None}, scale=args.scale)
    print(f"summary: {ds.sizes.get('prep', 0)} preparations, {ds.sizes.get('alpha', 0)} angles, "
          f"{int(ds['fit_status'].sum()) if 'fit_status' in ds else 0} fits, "
          f"{ds.attrs['n_layers_static']} static and {ds.attrs['n_layers_flowing']} flowing layers")
    return 0


def _figures(args) -> int:
    from ..datasets import read
    from ..figures import make_figures
    check_outdir(args.outdir)
    paths = make_figures(read(args.summary, "Summary"), args.outdir, dpi=args.dpi, only=args.only)
    for p in paths:
        print(p)
    return 0


def _table(args) -> int:
    from ..datasets import read
    from ..figures.table import write_table1
    from ..figures.findings import findings_markdown
    check_outdir(args.outdir)
    summary = read(args.summary, "Summary")
    for p in write_table1(summary, args.outdir):
        print(p)
    path = Path(args.outdir) / "findings.md"
    path.write_text(findings_markdown(summary))
    print(path)
    return 0


def check_outdir(path) -> None:
    """Refuse (InputError) an output folder that is a file or cannot be created."""
    from pathlib import Path

    from ..errors import InputError
    from ..io import check_output
    if Path(path).exists() and not Path(path).is_dir():
        raise InputError(f"--outdir {path}: is a file, not a folder")
    check_output(Path(path) / "_", option="--outdir")


def _resources(args):
    import shlex

    from ..io import check_output
    from .resources import build, write
    check_output(args.out)
    command = "incline resources " + " ".join(shlex.quote(str(d)) for d in args.bench_dirs) \
        + f" --out {shlex.quote(args.out)}"
    content = build(args.bench_dirs, command, args.note)
    write(content, args.out)
    for name, m in content["models"].items():
        print(f"{name:16s} jobs {m['jobs']:4d}  fit ratio {m['fit_ratio']}")
    for key, rows in content["validation"].items():
        print(key)
        for name, row in rows.items():
            print(f"  {name:16s} {row}")
    return 0


def _respond_parent() -> argparse.ArgumentParser:
    """The parser of ``incline respond``, to share its options."""
    from ..response import cli as rcli
    tmp = argparse.ArgumentParser(add_help=False)
    sub = tmp.add_subparsers()
    rcli.register(sub)
    return sub.choices.get("respond")


def register(sub):
    p = sub.add_parser("outcomes", help="table of the outcomes of Layer files (static, flowing)")
    p.add_argument("layers", nargs="+", help="Layer netCDF files")
    p.add_argument("--out", required=True, help="outcomes netCDF file to write")
    p.set_defaults(func=_outcomes)

    r = sub.add_parser("respond-batch", parents=[_respond_parent()], add_help=False,
                       conflict_handler="resolve",
                       help="incline respond on one batch of a layer's load points")
    r.add_argument("-h", "--help", action="help", help="show this help message and exit")
    add_option(r, "batch")
    add_option(r, "batch_size", required=True,
               help="load points per batch (the last batch may be shorter)")
    r.set_defaults(func=_respond_batch)

    c = sub.add_parser("collect", help="all datasets of the study into summary.nc")
    c.add_argument("--outcomes", required=True, help="outcomes file (incline outcomes)")
    c.add_argument("--profiles", nargs="*", default=[], help="Profiles files")
    c.add_argument("--fits", nargs="*", default=[], help="fit files (incline fit)")
    c.add_argument("--micro", nargs="*", default=[], help="aggregated Micro files")
    c.add_argument("--alpha-c", nargs="*", default=[], help="alpha_c files (incline alpha-c)")
    c.add_argument("--modes", nargs="*", default=[],
                   help="Modes aggregates (incline modes-aggregate) of the static (prep, alpha)")
    c.add_argument("--snapshot", nargs=2, metavar=("LAYER", "MICRO"),
                   help="the layer of figure 1 and its Micro file")
    c.add_argument("--sliding", nargs=2, metavar=("LAYER", "MICRO"),
                   help="the layer of figure 6d (near alpha_c) and its Micro file")
    c.add_argument("--preps", nargs="*", default=None, help="preparations, in order")
    c.add_argument("--scale", default="", help="name of the scale")
    c.add_argument("--out", required=True, help="summary netCDF file to write")
    c.set_defaults(func=_collect)

    f = sub.add_parser("figures", help="the paper's figures 1-6 from summary.nc (PNG and PDF)")
    f.add_argument("summary", help="summary.nc (incline collect)")
    f.add_argument("--outdir", required=True, help="folder of the figures")
    add_option(f, "dpi")
    f.add_argument("--only", nargs="*", default=None, help="figure names (default: all)")
    f.set_defaults(func=_figures)

    t = sub.add_parser("table", help="table 1 from summary.nc (CSV, Markdown, LaTeX) and the "
                       "measured findings beside the paper's (findings.md)")
    t.add_argument("summary", help="summary.nc (incline collect)")
    t.add_argument("--outdir", required=True, help="folder of the table files")
    t.set_defaults(func=_table)

    p = sub.add_parser("resources", help="fit the rules' cost models to benchmark files",
                       description="Read Snakemake benchmark files (results/<scale>/benchmarks) "
                                   "and the layers next to them, fit each rule's wall time and "
                                   "memory model, cross-validate between the folders, and "
                                   "write the YAML file the workflow derives resources from.")
    p.add_argument("bench_dirs", nargs="+", help="benchmark folders, results/<scale>/benchmarks")
    p.add_argument("--out", required=True, help="YAML file to write (workflow/resources.yaml)")
    p.add_argument("--note", default="", help="a remark recorded in the file (where the runs "
                                               "were made, what is gone)")
    p.set_defaults(func=_resources)

