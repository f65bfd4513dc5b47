"""Wall time of one layer per protocol (issue 4 targets: RL, AV < 2 min, GG < 3 min at N = 3600).

Usage: python benchmarks/prepare_times.py [N] [PREPS] [ALPHA]
Prints one line per protocol with outcome, h, phi_bulk, Z_bulk, simulated, wall and CPU time
(CPU time of this process: on a shared machine it is the fairer figure for one core).
"""
import sys
import time

import numba

from incline.prepare import PrepareConfig, prepare_layer

n = int(sys.argv[1]) if len(sys.argv) > 1 else 3600
preps = sys.argv[2].split(",") if len(sys.argv) > 2 else ["RL", "AV", "GG"]
alpha = float(sys.argv[3]) if len(sys.argv) > 3 else 0.0
print(f"N={n} alpha={alpha} threads={numba.get_num_threads()}")
for prep in preps:
    t = time.perf_counter()
    c = time.process_time()
    ds = prepare_layer(PrepareConfig(prep=prep, alpha=alpha, n_grains=n, seed=0))
    a = ds.attrs
    info = " ".join(f"{k[5:]}={v:.3g}" for k, v in a.items() if k.startswith("info_"))
    print(f"{prep}: {a['outcome']} h={a['h']:.2f} phi_bulk={a['phi_bulk']:.3f} Z_bulk={a['Z_bulk']:.2f} "
          f"sim_time={a['sim_time']:.1f} wall={time.perf_counter() - t:.1f}s "
          f"cpu={time.process_time() - c:.1f}s  {info}", flush=True)
