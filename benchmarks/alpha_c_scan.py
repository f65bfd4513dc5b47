"""Scan of the unjamming angle: fraction of seeds reaching a static layer against alpha.

Usage: python benchmarks/alpha_c_scan.py N PREPS ALPHAS SEEDS [MAX_TIME] [PROCS]
  e.g. python benchmarks/alpha_c_scan.py 300 RL,AV,GG 14,16,18,20,22,24 0,1,2,3 400 2
Prints the static fraction table, alpha_c and the transition width per preparation
(incline.prepare.alpha_c), the longest time any static layer needed to stop compared
with max_time, and the smallest kinetic energy per grain of a layer ending `flowing`
(is the time limit long enough? a flowing layer far above the quench switch ke_switch = 1e-4
is flowing, not about to stop).
"""
import sys
import time
from multiprocessing import Pool

import numba

from incline.prepare import PrepareConfig, prepare_layer
from incline.prepare.alpha_c import static_fraction


def one(args):
    numba.set_num_threads(1)
    prep, alpha, seed, n, max_time = args
    t = time.perf_counter()
    ds = prepare_layer(PrepareConfig(prep=prep, alpha=alpha, n_grains=n, seed=seed, max_time=max_time))
    a = ds.attrs
    settle = a.get("info_t_settle", a["sim_time"])
    mob = ds.fixed.values == 0
    m, r = ds.mass.values[mob], ds.radius.values[mob]
    ke = 0.5 * (m * (ds.vx.values[mob] ** 2 + ds.vy.values[mob] ** 2)
                + 0.5 * m * r * r * ds.w.values[mob] ** 2).sum() / mob.sum()
    return prep, alpha, seed, a["outcome"], settle, time.perf_counter() - t, ke


if __name__ == "__main__":
    n = int(sys.argv[1])
    preps = sys.argv[2].split(",")
    alphas = [float(a) for a in sys.argv[3].split(",")]
    seeds = [int(s) for s in sys.argv[4].split(",")]
    max_time = float(sys.argv[5]) if len(sys.argv) > 5 else 400.0
    procs = int(sys.argv[6]) if len(sys.argv) > 6 else 2
    jobs = [(p, a, s, n, max_time) for p in preps for a in alphas for s in seeds]
    t0 = time.perf_counter()
    with Pool(procs) as pool:
        rows = pool.map(one, jobs, chunksize=1)
    print(f"N={n} max_time={max_time} runs={len(rows)} wall={time.perf_counter() - t0:.0f}s")
    for r in sorted(rows):
        print(f"  {r[0]} alpha={r[1]:g} seed={r[2]}: {r[3]:8s} t_settle={r[4]:7.1f} "
              f"KE/grain={r[6]:.3g} wall={r[5]:.1f}s")
    ds = static_fraction([r[:4] for r in rows])
    for prep in ds.prep.values:
        fr = " ".join(f"{a:g}:{float(f):.2f}" for a, f in zip(ds.alpha.values, ds.static_fraction.sel(prep=prep).values))
        st = [r for r in rows if r[0] == prep and r[3] == "static"]
        longest = max((r[4] for r in st), default=float("nan"))
        fl = [r for r in rows if r[0] == prep and r[3] == "flowing"]
        ke_fl = min((r[6] for r in fl), default=float("nan"))
        print(f"{prep}: static fraction {fr}")
        print(f"{prep}: alpha_c = {float(ds.alpha_c.sel(prep=prep)):.2f} deg, width = "
              f"{float(ds.transition_width.sel(prep=prep)):.2f} deg; longest settling of a static "
              f"layer {longest:.1f} of max_time {max_time:g}; smallest final KE/grain of a "
              f"flowing layer {ke_fl:.3g}; mean wall per run "
              f"{sum(r[5] for r in rows if r[0] == prep) / max(1, sum(r[0] == prep for r in rows)):.1f}s")
