"""Speed and memory of the vibration modes (issue 18: N = 3600, 10 800 dofs; full spectrum
by dense eigh under 2 min on one core, or the lowest 200 modes by shift-invert under 20 s;
memory under 4 GB).

    python benchmarks/modes.py [LAYER.nc] [--k 200] [--skip-full]

One thread (OPENBLAS_NUM_THREADS=1 unless set). Without a layer file, the synthetic jittered
triangular packing of about 3600 discs of ``incline.response.synthetic`` (forces not
balanced: the cost is the same). Prints tab-separated lines: the reference (a dense matrix
product, GFLOP/s of this core now: compare runs by it), assembly, lowest-k per contact rule,
full eigh of one rule (eigenvalues and vectors), the peak resident memory after each phase,
and the ratio full / lowest.
"""
from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import resource  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from incline.io import read_netcdf  # noqa: E402
from incline.modes import DynamicalMatrix  # noqa: E402
from incline.modes.defaults import SHIFT  # noqa: E402
from incline.modes.spectrum import full_spectrum, lowest_modes  # noqa: E402
from incline.response.synthetic import jittered_packing  # noqa: E402


def peak_gb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6   # kB -> GB (Linux)


def line(*items):
    print("\t".join(str(i) for i in items), flush=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("layer", nargs="?")
    ap.add_argument("--k", type=int, default=200)
    ap.add_argument("--skip-full", action="store_true")
    args = ap.parse_args()
    ds = read_netcdf(args.layer) if args.layer else jittered_packing(125, 29, seed=0)
    a = np.random.default_rng(0).normal(size=(2000, 2000))
    t = time.perf_counter(); a @ a; t = time.perf_counter() - t
    line("reference_gemm_2000", f"{t:.3f} s", f"{2 * 2000 ** 3 / t / 1e9:.1f} GFLOP/s")
    t = time.perf_counter(); dm = DynamicalMatrix(ds, require_static=False)
    line("assembly", f"{time.perf_counter() - t:.3f} s", f"{dm.ndof} dofs",
         f"{dm.grain.size} grains", f"peak {peak_gb():.2f} GB")
    t_low, w_low = {}, {}
    for rule in ("sticking", "sliding"):
        D = dm.matrix(rule)
        t = time.perf_counter(); w, v = lowest_modes(D, args.k, SHIFT * dm.kn)
        t_low[rule] = time.perf_counter() - t
        w_low[rule] = w
        line(f"lowest_{args.k}_{rule}", f"{t_low[rule]:.2f} s",
             f"omega^2/kn {w[0] / dm.kn:.3e} .. {w[-1] / dm.kn:.3e}", f"peak {peak_gb():.2f} GB")
    if args.skip_full:
        return
    D = dm.matrix("sticking")
    t = time.perf_counter(); w_all, _ = full_spectrum(D, vectors=False)
    t_vals = time.perf_counter() - t
    line("full_eigvalsh_sticking", f"{t_vals:.1f} s", f"peak {peak_gb():.2f} GB")
    t = time.perf_counter(); w_full, v_full = full_spectrum(D)
    t_full = time.perf_counter() - t
    line("full_eigh_sticking", f"{t_full:.1f} s", f"peak {peak_gb():.2f} GB")
    err = np.abs(w_full[:args.k] - w_low["sticking"]).max() / w_full.max()
    line("lowest_vs_full_max_rel_diff", f"{err:.1e}")
    line("ratio_full_over_lowest", f"{t_full / t_low['sticking']:.1f}")


if __name__ == "__main__":
    main()
