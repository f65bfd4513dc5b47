"""What the AV flow store saves: AV layers of one seed at several angles, each prepared alone
and then through one store (incline.prepare.flow_store), with their CPU times and a check
that the two sets of layers are the same bit for bit.

    NUMBA_NUM_THREADS=1 python benchmarks/av_flow_store.py [--n-grains 3600]
        [--av-flow-alpha 18] [--alphas 0,7.5,14] [--seed 0] [--out DIR]

Every layer is one ``incline prepare`` process (the workflow's job; CPU time of the child,
Python start-up and numba's cache load included, about the same in both modes), after a
warm-up layer of N = 100. Alone and shared runs alternate angle by angle, so that both see
the same machine load. Prints one line per layer, then the totals and the saving.
The defaults are the paper scale's (N = 3600, aspect 1/6, av_flow_alpha 18).
"""
from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def child_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def prepare(n, alpha, seed, flow_alpha, out, store=None, aspect=0.1667):
    """CPU seconds of one ``incline prepare`` of an AV layer."""
    cmd = [str(Path(sys.executable).parent / "incline"), "prepare", "--prep", "AV", "--alpha", str(alpha),
           "--seed", str(seed), "--n-grains", str(n), "--aspect", str(aspect),
           "--av-flow-alpha", str(flow_alpha), "--out", str(out)]
    if store:
        cmd += ["--av-flow-store", str(store)]
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    c = child_cpu()
    subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return child_cpu() - c


def same(a_path, b_path):
    import numpy as np
    from incline.io import read_netcdf
    a, b = read_netcdf(a_path), read_netcdf(b_path)
    for v in a.data_vars:
        if not np.array_equal(a[v].values, b[v].values, equal_nan=a[v].dtype.kind == "f"):
            return False
    return a.attrs["outcome"] == b.attrs["outcome"] and a.attrs["sim_time"] == b.attrs["sim_time"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-grains", type=int, default=3600)
    ap.add_argument("--av-flow-alpha", type=float, default=18.0)
    ap.add_argument("--alphas", default="0,7.5,14")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    alphas = [float(a) for a in args.alphas.split(",")]
    out = Path(args.out or tempfile.mkdtemp(prefix="av_flow_store_"))
    (out / "alone").mkdir(parents=True, exist_ok=True)
    (out / "shared").mkdir(parents=True, exist_ok=True)
    store = out / "store"
    prepare(120, 5.0, 0, 20.0, out / "warmup.nc", aspect=0.25)   # the tests' AV layer
    print(f"# N = {args.n_grains}, av_flow_alpha {args.av_flow_alpha}, seed {args.seed}, "
          f"angles {alphas}; load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    alone, shared, identical = [], [], []
    for a in alphas:
        pa, ps = out / "alone" / f"alpha{a:g}.nc", out / "shared" / f"alpha{a:g}.nc"
        alone.append(prepare(args.n_grains, a, args.seed, args.av_flow_alpha, pa))
        shared.append(prepare(args.n_grains, a, args.seed, args.av_flow_alpha, ps, store))
        identical.append(same(pa, ps))
        from incline.io import read_netcdf
        outcome = read_netcdf(pa).attrs["outcome"]
        print(f"alpha {a:5.2f}: {outcome:8s} alone {alone[-1]:6.1f} s CPU, shared "
              f"{shared[-1]:6.1f} s CPU, identical {identical[-1]}")
    flow = alone[0] - sum(shared[1:]) / max(1, len(shared) - 1) if len(alphas) > 1 else float("nan")
    print(f"total: alone {sum(alone):.1f} s, shared {sum(shared):.1f} s "
          f"({sum(alone) / sum(shared):.2f}x); the flow stage ~ {flow:.1f} s (alone minus shared, "
          f"mean over the layers that read it); every layer identical: {all(identical)}; "
          f"load average {os.getloadavg()[0]:.2f}")
    return 0 if all(identical) else 1


if __name__ == "__main__":
    sys.exit(main())
