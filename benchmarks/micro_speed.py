"""Speed of the contact-network analysis (incline.micro.analyse_layer) against N: one core.

    .venv/bin/python benchmarks/micro_speed.py [--repeat N]

The layers are tests/test_micro_builders.jittered_layer (a jittered hex lattice of
polydisperse discs, about 2 contacts per grain) of 900, 3600 and 14400 grains. Each is
analysed once (numba compilation, caches), then timed ``--repeat`` times; the figure is the
median. The reference is the 900-grain layer of the same run: the last column is the time
ratio against it next to the grain ratio (equal for a cost linear in N; an accidental
O(N^2) step or Python loop over contacts shows as a time ratio far above the grain ratio).
"""
import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"                      # one core, before numpy loads BLAS

import argparse  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from incline.micro import analyse_layer  # noqa: E402
from test_micro_builders import jittered_layer  # noqa: E402

SIZES = [(30, 29), (60, 59), (120, 119)]     # (columns, mobile rows): 900, 3600, 14400 grains


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    try:
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    except (AttributeError, OSError):
        pass
    ref = None
    for M, R in SIZES:
        ds = jittered_layer(M, R, seed=1)
        n, nc = ds.sizes["grain"], ds.sizes["contact"]
        analyse_layer(ds)
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            analyse_layer(ds)
            times.append(time.perf_counter() - t0)
        t = statistics.median(times)
        ref = ref or (n, t)
        print(f"N = {n:6d} ({nc:6d} contacts): median {1e3 * t:8.1f} ms over {args.repeat} "
              f"(min {1e3 * min(times):.1f})   time ratio vs N = {ref[0]}: {t / ref[1]:6.2f} "
              f"(grain ratio {n / ref[0]:.0f})")


if __name__ == "__main__":
    main()
