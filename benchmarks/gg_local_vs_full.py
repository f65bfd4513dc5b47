"""GG fast scheme (local relaxation between drops) against the slow reference (whole layer
relaxed after every drop), on small systems: same layer statistics? (issue 4)

Usage: python benchmarks/gg_local_vs_full.py [N] [SEEDS] [FIELD=VALUE ...]
(FIELD=VALUE: PrepareConfig overrides for the local scheme, e.g. gg_active_radius=6)
Prints, for each scheme, the mean and standard error over seeds of phi_bulk, Z_bulk and the
contact-angle anisotropy (the order-2 and order-4 Fourier amplitudes of P(psi) in the bulk,
from incline.micro), the mean steps per drop and the wall time, then the differences in
units of their combined standard error.
"""
import sys
import time

import numpy as np

from incline.micro import analyse_layer
from incline.prepare import PrepareConfig, prepare_layer

n = int(sys.argv[1]) if len(sys.argv) > 1 else 200
ASPECT = 0.5  # a tall, narrow box: a thick layer (h ~ 10 at N = 200) from few grains
seeds = range(int(sys.argv[2]) if len(sys.argv) > 2 else 4)
local_kw = {k: float(v) for k, v in (a.split("=", 1) for a in sys.argv[3:])}
res = {}
for scheme in ("local", "full"):
    rows = []
    t0 = time.perf_counter()
    for s in seeds:
        kw = local_kw if scheme == "local" else {}
        ds = prepare_layer(PrepareConfig(prep="GG", alpha=0.0, n_grains=n, seed=s, gg_scheme=scheme,
                                         aspect=ASPECT, **kw))
        m = analyse_layer(ds)
        a2 = float(np.hypot(m["fourier_a"].sel(harmonic=2), m["fourier_b"].sel(harmonic=2)))
        a4 = float(np.hypot(m["fourier_a"].sel(harmonic=4), m["fourier_b"].sel(harmonic=4)))
        rows.append((ds.attrs["phi_bulk"], float(m["Z"]), a2, a4, ds.attrs["info_drop_steps_mean"]))
    wall = time.perf_counter() - t0
    r = np.array(rows)
    res[scheme] = r
    mean, se = r.mean(0), r.std(0, ddof=1) / np.sqrt(len(r))
    print(f"{scheme:5s}: phi {mean[0]:.4f}+-{se[0]:.4f}  Z {mean[1]:.3f}+-{se[1]:.3f}  "
          f"|a2| {mean[2]:.3f}+-{se[2]:.3f}  |a4| {mean[3]:.3f}+-{se[3]:.3f}  "
          f"steps/drop {mean[4]:.0f}  wall {wall:.1f}s ({wall / len(r):.1f}s per layer)", flush=True)
lo, fu = res["local"], res["full"]
z = (lo.mean(0) - fu.mean(0)) / np.sqrt(lo.var(0, ddof=1) / len(lo) + fu.var(0, ddof=1) / len(fu))
print("difference local - full in combined standard errors: "
      f"phi {z[0]:+.2f}  Z {z[1]:+.2f}  |a2| {z[2]:+.2f}  |a4| {z[3]:+.2f}")
