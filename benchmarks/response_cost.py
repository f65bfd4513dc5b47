"""Cost of one `respond` job of the workflow (`incline respond-batch`, the rule's options) at a
given N, against a reference commit's code, and where its time goes.

    python benchmarks/response_cost.py [--layers A.nc B.nc ...] [--prepare RL:10:0,GG:10:0]
        [--n-grains 3600] [--workdir /tmp/incline-respond-cost] [--ref 976a0d0] [--repeat 2]
        [--loads 13] [--thetas -60 -30 0 30 60] [--w 6] [--no-split]

Layers: the files given, or prepared here (``incline prepare --prep P --alpha A --seed S
--n-grains N --aspect 0.1667 --max-time 1000``, one thread; kept in ``--workdir`` and reused).
Each job is the rule's command, ``incline respond-batch LAYER --batch 0 --batch-size LOADS
--loads LOADS --theta ... --method incremental --w W --F0 1``, in a fresh process with the
workflow's environment (``NUMBA_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1``),
once with this checkout's code and once with ``--ref``'s (``git archive REF src`` into the
work folder, first on ``PYTHONPATH``, same Python environment), interleaved, ``--repeat``
times; the figure is the job's CPU time (user + system of the child, as Snakemake's
benchmark ``cpu_time``), best of the repeats, and the ratio ref / new. Timings on a shared
machine are noisy: compare the ratio, not the seconds. The two results are compared: the
largest |sigma_new - sigma_ref| over the peak |sigma_ref| of its (load, theta), and whether
every path's integer diagnostics (events, status, counts) are equal.

The split (this checkout's code, in this process, after one warm-up job): the start-up of a
job (a fresh process importing what ``respond-batch`` imports and loading the numba cache),
then reading, the load choice, building the stiffness and its LU, the incremental paths
(of which: Woodbury solves, the per-grain inverse columns, the rates and event search),
the coarse-graining and the writing.
"""
from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
ENV = {"NUMBA_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
STARTUP = ("import time; t = time.process_time(); import incline.cli, incline.datasets, "
           "incline.io, incline.response.api, incline.workflow.cli, xarray, netCDF4; "
           "import numpy as np; from incline.response import coarse; "
           "coarse._weights_kernel(*(np.zeros(1),) * 4, np.ones(1), np.ones(1), 10.0, 1.0, 1, "
           "1.0, np.zeros((1, 1))); print(time.process_time() - t)")


def child_cpu(cmd, env):
    """(user + system CPU seconds of the finished child, wall seconds)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), wall


def job_argv(layer, out, args):
    return ["respond-batch", str(layer), "--batch", "0", "--batch-size", str(args.loads),
            "--loads", str(args.loads), "--theta", *[str(t) for t in args.thetas],
            "--method", "incremental", "--w", str(args.w), "--F0", "1", "--out", str(out)]


def incline_cmd(*argv):
    """The ``incline`` command of this Python environment (with ``PYTHONPATH``'s code first)."""
    return [sys.executable, "-c", "import sys; from incline.cli import main; "
            "sys.exit(main(sys.argv[1:]))", *argv]


def job_cmd(layer, out, args):
    return incline_cmd(*job_argv(layer, out, args))


def env_for(src=None):
    env = dict(os.environ, **ENV)
    if src is not None:
        env["PYTHONPATH"] = f"{src}{os.pathsep}{env['PYTHONPATH']}" if env.get("PYTHONPATH") else str(src)
    return env


def prepare(spec, n, workdir):
    prep, alpha, seed = spec.split(":")
    path = workdir / f"{prep}_a{alpha}_s{seed}_N{n}.nc"
    if not path.exists():
        print(f"preparing {path.name} ...", flush=True)
        cpu, wall = child_cpu(incline_cmd("prepare", "--prep", prep, "--alpha", alpha, "--seed",
                                          seed, "--n-grains", str(n), "--aspect", "0.1667",
                                          "--max-time", "1000", "--out", str(path)), env_for())
        print(f"  {cpu:.1f} s CPU, {wall:.1f} s wall", flush=True)
    return path


def compare(ref, new):
    """(largest |sigma_new - sigma_ref| / peak |sigma_ref| per (load, theta), integer
    diagnostics equal, events in all)."""
    import xarray as xr
    a, b = xr.open_dataset(ref), xr.open_dataset(new)
    sa, sb = a["sigma"].values, b["sigma"].values
    with np.errstate(invalid="ignore", divide="ignore"):
        peak = np.max(np.abs(np.nan_to_num(sa)), axis=(-2, -1), keepdims=True)
        rel = np.abs(sb - sa) / peak
    rel = float(np.nanmax(rel)) if np.isfinite(rel).any() else 0.0
    same_nan = bool(np.array_equal(np.isnan(sa), np.isnan(sb)))
    ints = [v for v in a.data_vars if a[v].dtype.kind in "iu"]
    same = same_nan and all(v in b and np.array_equal(a[v].values, b[v].values) for v in ints)
    return rel, same, int(a["path_events"].sum())


def split(layer, out, args):
    """Seconds (process CPU) of the phases of one job run in this process."""
    import incline.datasets
    import incline.io
    import incline.response.api as api
    import incline.response.incremental as inc
    import incline.response.linear as lin
    import incline.response.loads as loads
    from incline.cli import main
    spent = {}
    originals = []

    def timed(owner, name, key):
        f = getattr(owner, name)
        originals.append((owner, name, f))

        def g(*a, **k):
            t = time.process_time()
            try:
                return f(*a, **k)
            finally:
                spent[key] = spent.get(key, 0.0) + time.process_time() - t
        setattr(owner, name, g)

    timed(incline.datasets, "read", "read the layer")
    timed(loads, "choose_load_grains", "choose the loads")
    timed(lin.LinearResponse, "__init__", "network and stiffness")
    timed(inc.BaseSolver, "__init__", "base state: stiffness and LU")
    timed(inc, "path_response", "incremental paths")
    timed(inc.BaseSolver, "solve", "  Woodbury solves")
    timed(inc.BaseSolver, "_grain_columns", "  inverse columns per grain")
    timed(inc, "_rates", "  contact rates")
    timed(inc, "_first_violation", "  pivot search")
    timed(inc, "_first_event", "  event search")
    timed(api, "_profiles", "coarse-graining")
    timed(incline.io, "write_netcdf", "write")
    t = time.process_time()
    try:
        main(job_argv(layer, out, args))
    finally:
        for owner, name, f in originals:
            setattr(owner, name, f)
    spent["total (in process)"] = time.process_time() - t
    return spent


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--layers", nargs="*", default=[])
    ap.add_argument("--prepare", default="")
    ap.add_argument("--n-grains", type=int, default=3600)
    ap.add_argument("--workdir", default=str(Path(tempfile.gettempdir()) / "incline-respond-cost"))
    ap.add_argument("--ref", default="976a0d0", help="commit of the reference code ('' : none)")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--loads", type=int, default=13)
    ap.add_argument("--thetas", type=float, nargs="+", default=[-60.0, -30.0, 0.0, 30.0, 60.0])
    ap.add_argument("--w", type=float, default=6.0)
    ap.add_argument("--no-split", action="store_true")
    args = ap.parse_args(argv)
    work = Path(args.workdir)
    work.mkdir(parents=True, exist_ok=True)
    layers = [Path(p) for p in args.layers]
    layers += [prepare(s, args.n_grains, work) for s in args.prepare.split(",") if s]
    from incline.datasets import read_attrs
    for layer in list(layers):
        outcome = read_attrs(layer, "Layer").get("outcome")
        if outcome != "static":
            print(f"{layer.name}: outcome {outcome!r}, no load: left out")
            layers.remove(layer)
    if not layers:
        ap.error("give --layers or --prepare (static layers)")
    variants = {"new": None}
    if args.ref:
        src = work / f"src-{args.ref}"
        if not src.exists():
            src.mkdir()
            archive = subprocess.run(["git", "-C", str(ROOT), "archive", args.ref, "src"],
                                     check=True, capture_output=True).stdout
            subprocess.run(["tar", "-x", "-C", str(src)], input=archive, check=True)
        variants = {"ref": src / "src", "new": None}
    outs = {v: work / f"out-{v}" for v in variants}
    for d in outs.values():
        d.mkdir(exist_ok=True)
    print(f"{args.loads} loads x {len(args.thetas)} thetas per job, method incremental, w = "
          f"{args.w}; CPU seconds, best of {args.repeat}" + (f"; ref = {args.ref}" if args.ref else ""))
    for v, src in variants.items():    # warm the numba caches
        child_cpu(job_cmd(layers[0], outs[v] / "warm.nc", args), env_for(src))
        (outs[v] / "warm.nc").unlink()
    start = {v: min(float(subprocess.run([sys.executable, "-c", STARTUP], env=env_for(src),
                                         check=True, capture_output=True, text=True).stdout)
                    for _ in range(3)) for v, src in variants.items()}
    print("start-up (imports, numba cache), CPU: " +
          ", ".join(f"{v} {s:.2f} s" for v, s in start.items()))
    rows = []
    for layer in layers:
        best = {v: (np.inf, np.inf) for v in variants}
        for _ in range(args.repeat):
            for v, src in variants.items():
                out = outs[v] / layer.name
                out.unlink(missing_ok=True)
                cpu, wall = child_cpu(job_cmd(layer, out, args), env_for(src))
                best[v] = (min(best[v][0], cpu), min(best[v][1], wall))
        line = f"{layer.name}: new {best['new'][0]:6.2f} s CPU ({best['new'][1]:.2f} wall)"
        if "ref" in variants:
            rel, same, events = compare(outs["ref"] / layer.name, outs["new"] / layer.name)
            line += (f"; ref {best['ref'][0]:6.2f} s ({best['ref'][1]:.2f} wall); ratio ref/new "
                     f"{best['ref'][0] / best['new'][0]:.2f}; {events} events; sigma max rel diff "
                     f"{rel:.1e}; diagnostics {'equal' if same else 'DIFFER'}")
        print(line, flush=True)
        rows.append(best)
    if "ref" in variants:
        tot = {v: sum(r[v][0] for r in rows) for v in variants}
        print(f"all layers: new {tot['new']:.2f} s, ref {tot['ref']:.2f} s CPU, ratio "
              f"{tot['ref'] / tot['new']:.2f}; per job new {tot['new'] / len(rows):.2f} s")
    if not args.no_split:
        os.environ.update(ENV)
        for layer in layers:
            out = work / "split.nc"
            out.unlink(missing_ok=True)
            split(layer, out, args)          # warm (imports, numba)
            out.unlink()
            spent = split(layer, out, args)
            print(f"split of {layer.name} (CPU s; start-up {start['new']:.2f} s in a fresh process):")
            for k, s in spent.items():
                print(f"  {k:32s} {s:6.2f}")


if __name__ == "__main__":
    main()
