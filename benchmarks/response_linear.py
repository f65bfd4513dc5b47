"""Time of the linear response per load: assembly + factorization (once per layer), the
solves, and the bottom profiles.

    python benchmarks/response_linear.py [LAYER.nc [K]]   (or INCLINE_BENCH_LAYER=LAYER.nc)

With K > 0 (a layer file only), also the dynamic relaxation of the first K of the same loads
(3 angles each, timed once: it is seconds per load), and the ratio dynamic / linear per load
(the issue's figure of merit: at least 100 at N = 3600). The incremental Coulomb path
(``method="incremental"``) is timed once on all the loads, with its ratio to the linear one.

Without a layer file, a synthetic jittered triangular lattice of about 3600 discs
(125 x 29 rows, substrate included; forces not balanced, which does not change the cost).
Prints one tab-separated line per figure (median of ``REPEAT`` runs, seconds).
"""
from __future__ import annotations

import os
import sys
import time

import numpy as np

from incline.io import read_netcdf
from incline.response import respond
from incline.response.linear import LinearResponse
from incline.response.loads import choose_load_grains
from incline.response.synthetic import jittered_packing

REPEAT = 3
THETAS = (0.0, -60.0, 60.0)
N_LOADS = 12


def median_time(fn):
    ts = []
    for _ in range(REPEAT):
        t0 = time.perf_counter(); fn(); ts.append(time.perf_counter() - t0)
    return float(np.median(ts))


def main(argv):
    path = argv[1] if len(argv) > 1 else os.environ.get("INCLINE_BENCH_LAYER")
    ds = read_netcdf(path) if path else jittered_packing(125, 28, seed=0, frac_sliding=0.02)
    src = path or "synthetic jittered lattice"
    loads = choose_load_grains(ds, N_LOADS, 0)
    respond(ds, THETAS, load_grains=loads[:1])                     # JIT warm-up
    t_fact = median_time(lambda: LinearResponse(ds))
    lr = LinearResponse(ds)
    t_solve = median_time(lambda: lr.point_loads(loads, THETAS, 1.0)) / loads.size
    t_all = median_time(lambda: respond(ds, THETAS, load_grains=loads)) / loads.size
    print(f"# {src}: N = {ds.sizes['grain']}, contacts = {ds.sizes['contact']}, "
          f"dofs = {lr.ndof}, loads = {loads.size}, thetas = {len(THETAS)}")
    print(f"factorization_s\t{t_fact:.4f}\t(assembly + splu, once per layer)")
    print(f"solve_per_load_s\t{t_solve:.5f}\t({len(THETAS)} thetas, with refinement and contact forces)")
    print(f"respond_per_load_s\t{t_all:.4f}\t(whole respond(), factorization and profiles included, / loads)")
    t0 = time.perf_counter()
    inc = respond(ds, THETAS, load_grains=loads, method="incremental")
    t_inc = (time.perf_counter() - t0) / loads.size
    print(f"incremental_per_load_s\t{t_inc:.4f}\t(whole respond(method='incremental'), timed once, "
          f"/ loads; {int(inc.path_events.values.sum())} contact events, "
          f"{int((inc.path_status.values != 0).sum())} (load, theta) without a quasi-static path)")
    print(f"ratio_incremental_over_linear_respond\t{t_inc / t_all:.1f}")
    k = int(argv[2]) if len(argv) > 2 and path else 0
    if k > 0:
        t0 = time.perf_counter()
        respond(ds, THETAS, load_grains=loads[:k], method="dynamic")
        t_dyn = (time.perf_counter() - t0) / k
        print(f"dynamic_per_load_s\t{t_dyn:.3f}\t({k} loads, {len(THETAS)} thetas, baseline relaxation included, / loads)")
        print(f"ratio_dynamic_over_linear_respond\t{t_dyn / t_all:.0f}")
        print(f"ratio_dynamic_over_linear_solve\t{t_dyn / t_solve:.0f}")
        print(f"ratio_dynamic_over_incremental\t{t_dyn / t_inc:.0f}")


if __name__ == "__main__":
    main(sys.argv)
