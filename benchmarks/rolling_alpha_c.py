"""alpha_c against the rolling friction mu_r (issue 19 item 5; docs/dem.md "Rolling resistance").

    SEEDS=0,1,2,3 RES=0.25 NUMBA_NUM_THREADS=1 nice -n 10 \
        python benchmarks/rolling_alpha_c.py PREP N OUTDIR MU_R [MU_R ...]

For each mu_r (in the order given): 4 layers (SEEDS) at alpha = 0 (phi_bulk there), then a
bracket search in steps of 2 deg from the previous mu_r's alpha_c (16 deg for the first)
and a bisection until the bracket is RES deg wide; at each angle the static fraction of the
SEEDS layers, an angle counts as static when it is >= 1/2; alpha_c = the bracket's middle.
Layers: `incline prepare --prep PREP --n-grains N --aspect 0.1667 --flow-detect on
--rolling-friction MU_R` (AV: --av-flow-alpha max(20, previous alpha_c + 4)), kept in OUTDIR
(a rerun reuses them); one JSON line per layer and per mu_r (``summary``) appended to
OUTDIR/results.jsonl. One process, one layer at a time.

    python benchmarks/rolling_alpha_c.py table OUTDIR/results.jsonl [...]

prints the Markdown table of docs/dem.md.
"""
import json, subprocess, sys, time, os
from pathlib import Path
import xarray as xr
def table(files):
    """The Markdown table of results.jsonl files."""
    import collections
    import numpy as np
    rows = [json.loads(l) for f in files for l in open(f)]
    layers = [r for r in rows if not r.get("summary")]
    summ = [r for r in rows if r.get("summary")]
    print("| prep | mu_r | alpha_c (deg) | bracket: static fraction | phi_bulk at 0 deg | phi_bulk, static layers within 2 deg below alpha_c | h | layers | wall (s) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for s in summ:
        L = [r for r in layers if r["prep"] == s["prep"] and r["mu_r"] == s["mu_r"]]
        by = collections.defaultdict(list)
        for r in L:
            by[r["alpha"]].append(r)
        fr = lambda a: sum(r["outcome"] == "static" for r in by[a]) / len(by[a]) if by.get(a) else float("nan")
        p0 = [r["phi_bulk"] for r in by[0.0] if r["outcome"] == "static"]
        ac = s["alpha_c"]
        near = [r["phi_bulk"] for r in L if r["outcome"] == "static" and ac is not None and ac - 2 <= r["alpha"] < ac]
        h = [r["h"] for r in by[0.0]]
        wall = sum(r.get("wall", 0) for r in L)
        br = f"{s['alpha_lo']}: {fr(s['alpha_lo']):.2f}, {s['alpha_hi']}: {fr(s['alpha_hi']):.2f}" if ac is not None else "-"
        print(f"| {s['prep']} | {s['mu_r']} | {ac if ac is None else f'{ac:.3f}'} | {br} | "
              f"{np.mean(p0):.4f} +- {np.std(p0, ddof=1) if len(p0) > 1 else float('nan'):.4f} ({len(p0)}) | "
              f"{np.mean(near) if near else float('nan'):.4f} ({len(near)}) | {np.mean(h):.2f} | {len(L)} | {wall:.0f} |")
    errs = [r for r in layers if r["outcome"] == "error"]
    print(f"errors: {len(errs)}", [ (r['mu_r'], r['alpha'], r['seed'], r['err'][-120:]) for r in errs][:5])


if sys.argv[1] == "table":
    table(sys.argv[2:])
    sys.exit(0)
prep, N, out = sys.argv[1], int(sys.argv[2]), Path(sys.argv[3])
mus = [float(v) for v in sys.argv[4:]]
SEEDS = tuple(int(s) for s in os.environ.get("SEEDS", "0,1,2,3").split(","))
RES = float(os.environ.get("RES", "0.25"))
INC = str(Path(sys.executable).with_name("incline"))
out.mkdir(parents=True, exist_ok=True)
log = open(out / "results.jsonl", "a")
cache = {}

def layer(mu_r, alpha, seed, extra=()):
    key = (mu_r, round(alpha, 4), seed)
    if key in cache:
        return cache[key]
    f = out / f"{prep}_mur{mu_r}_a{alpha:.3f}_s{seed}.nc"
    if not f.exists():
        t0 = time.time()
        cmd = [INC, "prepare", "--prep", prep, "--alpha", f"{alpha}", "--n-grains", str(N),
               "--seed", str(seed), "--aspect", "0.1667", "--flow-detect", "on",
               "--rolling-friction", f"{mu_r}", "--out", str(f), *extra]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            rec = dict(prep=prep, mu_r=mu_r, alpha=alpha, seed=seed, outcome="error",
                       err=r.stderr[-300:], wall=time.time() - t0)
            print(json.dumps(rec), file=log, flush=True); print(rec, flush=True)
            cache[key] = rec
            return rec
    ds = xr.open_dataset(f)
    a = ds.attrs
    rec = dict(prep=prep, mu_r=mu_r, alpha=alpha, seed=seed, outcome=str(a["outcome"]),
               phi_bulk=float(a["phi_bulk"]), h=float(a["h"]), Z_bulk=float(a["Z_bulk"]),
               wall=float(a["wall_time"]), sim_time=float(a["sim_time"]))
    ds.close()
    print(json.dumps(rec), file=log, flush=True); print(rec, flush=True)
    cache[key] = rec
    return rec

def frac(mu_r, alpha, extra=()):
    recs = [layer(mu_r, alpha, s, extra) for s in SEEDS]
    return sum(r["outcome"] == "static" for r in recs) / len(recs)

guess = 16.0
for mu_r in mus:
    extra = ()
    if prep == "AV":
        extra = ("--av-flow-alpha", f"{max(20.0, guess + 4.0):.1f}")
    frac(mu_r, 0.0, extra)        # phi at alpha = 0
    a = round(guess * 2) / 2
    f = frac(mu_r, a, extra)
    lo = hi = None
    step = 2.0
    while lo is None or hi is None:
        if f >= 0.5:
            lo = a; a = a + step
        else:
            hi = a; a = a - step
        if lo is not None and hi is not None:
            break
        if a <= 0 or a >= 44:
            break
        f = frac(mu_r, a, extra)
    while lo is not None and hi is not None and hi - lo > RES:
        m = 0.5 * (lo + hi)
        if frac(mu_r, m, extra) >= 0.5:
            lo = m
        else:
            hi = m
    ac = 0.5 * (lo + hi) if lo is not None and hi is not None else None
    rec = dict(summary=True, prep=prep, mu_r=mu_r, alpha_lo=lo, alpha_hi=hi, alpha_c=ac, seeds=SEEDS, N=N)
    print(json.dumps(rec), file=log, flush=True); print(rec, flush=True)
    if ac is not None:
        guess = ac
