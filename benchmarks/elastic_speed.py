"""Speed of the elastic model and fit (issue 3): one core.

    .venv/bin/python benchmarks/elastic_speed.py [--repeat N] [--fits N]

Prints the median time of one response_profiles call (121 points on [-3, 3], three
components, the paper's table 1 GG alpha=0 material, theta = -60) and of whole fits of a
synthetic (prep, alpha): three theta values (0, -60, 60), 121 points, depth 0.978,
w_F = 0.18, the default 41 x 41 Delta(R, T) map. Targets: < 5 ms and < 30 s.
"""
import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"                      # one core, before numpy loads BLAS

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from incline.elastic import response_profiles, table1_parameters  # noqa: E402
from incline.elastic.fit import fit_profiles, synthetic_profiles  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=200)
    ap.add_argument("--fits", type=int, default=3)
    args = ap.parse_args()
    try:
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    except (AttributeError, OSError):
        pass
    t = np.linspace(-3.0, 3.0, 121)
    p = table1_parameters(0.0, "GG")
    response_profiles(t, theta=-60.0, **p)
    times = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        response_profiles(t, theta=-60.0, **p)
        times.append(time.perf_counter() - t0)
    print(f"response_profiles, 121 points x 3 components: median "
          f"{1e3 * statistics.median(times):.2f} ms over {args.repeat} calls "
          f"(min {1e3 * min(times):.2f}, max {1e3 * max(times):.2f})")
    fits = []
    for i, params in enumerate([table1_parameters(20.0, "GG"), table1_parameters(0.0, "GG"),
                                dict(tau=60.0, R=0.55, T=0.6, nu21=0.15)][: args.fits]):
        ds = synthetic_profiles(**params, t=t, depth=0.978, w_F=0.18, rel_std=0.2, seed=i)
        t0 = time.perf_counter()
        f = fit_profiles(ds)
        fits.append(time.perf_counter() - t0)
        print(f"  fit {i}: {fits[-1]:.1f} s, {f.attrs['n_model_evaluations']} model evaluations, "
              f"tau {float(f['tau']):.2f} (true {params['tau']:.2f}), "
              f"R {float(f['R']):.4f} ({params['R']:.4f}), T {float(f['T']):.4f} ({params['T']:.4f})")
    print(f"fit_profiles, 3 theta x 3 components x 121 points: median "
          f"{statistics.median(fits):.1f} s over {len(fits)} fits")


if __name__ == "__main__":
    main()
