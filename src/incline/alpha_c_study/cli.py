"""``incline alpha-c-study`` (the AlphaCStudy dataset from the scans' layers),
``incline alpha-c-study-figure`` (its figure) and ``incline alpha-c-study-table`` (its
Markdown table)."""
from __future__ import annotations

from ..parameters import add_option


def _collect(args):
    import json

    from ..datasets import read, read_attrs
    from ..io import check_output, write_netcdf
    from .collect import scan_from_layers, scans_of, study_dataset
    check_output(args.out)
    if not (args.scan or args.scans):
        raise ValueError("give --scan or --scans")
    given = []
    for group in args.scan or []:
        if len(group) < 3:
            raise ValueError(f"--scan {' '.join(group)}: give VARIANT PREP [STATE.json] LAYER...")
        variant, prep, *files = group
        state = None
        if files[0].endswith(".json"):
            with open(files[0]) as fh:
                state = json.load(fh)
            files = files[1:]
        given.append(scan_from_layers(variant, prep, [read_attrs(p, "Layer") for p in files],
                                      state, args.resolution))
    scans = []
    for path in args.scans or []:
        scans.extend(scans_of(read(path, "AlphaCStudy")))
    scans += given      # the --scan groups after the files: with --replace they win
    if args.replace:    # a scan given again replaces the earlier (a rerun after a fix)
        last = {(s["variant"], s["prep"]): k for k, s in enumerate(scans)}
        for k, s in enumerate(scans):
            if last[(s["variant"], s["prep"])] != k:
                print(f"replaced: {s['variant']} {s['prep']} ({len(s['layers'])} layers)")
        scans = [s for k, s in enumerate(scans) if last[(s["variant"], s["prep"])] == k]
    ds = study_dataset(scans, reference=args.reference, phi_angles=args.phi_angles)
    write_netcdf(ds, args.out)
    for v in ds.variant.values:
        for p in ds.prep.values:
            r = ds.sel(variant=v, prep=p)
            if int(r.scan_rounds) == -1 and not float(r.n_runs.sum()):
                continue
            print(f"{v} {p}: N = {int(ds.n_grains.sel(variant=v))}, h = {float(r.h):.2f}, "
                  f"alpha_c = {float(r.alpha_c):.2f} deg, width = {float(r.transition_width):.2f}"
                  f" deg, phi = {float(r.phi):.4f} +- {float(r.phi_se):.4f}"
                  f" ({str(r.scan_status.values) or 'no state'})")
    return 0


def _figure(args):
    from ..datasets import read
    from ..figures._common import save
    from ..figures.alpha_c_study import figure
    ds = read(args.study, "AlphaCStudy")
    for p in save(figure(ds), args.outdir, args.name, args.dpi):
        print(p)
    return 0


def _table(args):
    from ..datasets import read
    from .table import markdown
    print(markdown(read(args.study, "AlphaCStudy")), end="")
    return 0


def register(sub):
    p = sub.add_parser("alpha-c-study", help="the alpha_c study's dataset (AlphaCStudy) from "
                       "the layers of every (variant, prep) scan")
    p.add_argument("--scan", nargs="+", action="append",
                   metavar="VARIANT PREP [STATE.json] LAYER",
                   help="one scan: its variant's name, its preparation, optionally its last "
                   "round state (incline alpha-c-round), then its Layer files; repeat per scan")
    p.add_argument("--scans", nargs="+", metavar="STUDY.nc",
                   help="AlphaCStudy files (of single scans) whose scans are collected too")
    p.add_argument("--replace", action="store_true",
                   help="a scan (variant and preparation) given again replaces the earlier "
                   "one: later --scans files over earlier ones, --scan groups over all (a "
                   "scan rerun after a fix); without it, a scan given twice is refused")
    add_option(p, "study_reference", "--reference", dest="reference")
    add_option(p, "phi_angles")
    add_option(p, "study_resolution", "--resolution", dest="resolution")
    p.add_argument("--out", required=True, help="AlphaCStudy file to write (netCDF)")
    p.set_defaults(func=_collect)
    q = sub.add_parser("alpha-c-study-figure", help="alpha_c against h per preparation and "
                       "against each varied option (PNG and PDF)")
    q.add_argument("study", help="AlphaCStudy file (incline alpha-c-study)")
    q.add_argument("--outdir", required=True, help="folder of the figure")
    q.add_argument("--name", default="alpha_c_study", help="file name without extension; "
                   "default %(default)s")
    add_option(q, "dpi")
    q.set_defaults(func=_figure)
    t = sub.add_parser("alpha-c-study-table", help="the study's table and static counts per "
                       "angle, as the Markdown of docs/alpha_c.md")
    t.add_argument("study", help="AlphaCStudy file (incline alpha-c-study)")
    t.set_defaults(func=_table)
