"""GG with its drops at a longer time step (``gg_dt_over_tc``) against today's (the drops at
dt_over_tc = 1/50): the cost and the layer statistics on paired seeds (issue 17, lever 3:
GG <= 45 s at N = 3600 on one core, with phi, Z, |a2|, |a4| and the static fraction near
alpha_c within 1.5 standard errors of today's).

Usage:
    python benchmarks/gg_drop_dt.py run OUT.jsonl N ALPHAS SEEDS VARIANT[,VARIANT...] [FIELD=VALUE ...]
    python benchmarks/gg_drop_dt.py table OUT.jsonl [OUT2.jsonl ...]

``run``: one GG layer per (alpha, seed, variant), aspect 1/6 (unless a FIELD=VALUE sets it); a
variant is DT[+FIELD=VALUE...]: the drops' gg_dt_over_tc (0: today's, the layer's dt_over_tc)
and options of its own, e.g. ``0,0+gg_scheme=full`` for today's local drops against the full
reference (the whole layer relaxed after every drop) on the same seeds, interleaved so that
both see the same machine load. One record per layer appended to OUT.jsonl (a rerun skips the layers already there, so a killed run goes
on): outcome, phi_bulk, Z_bulk, the bulk contact-angle anisotropy |a2|, |a4| (the order-2
and order-4 Fourier amplitudes of P(psi) from incline.micro, static layers only), the mean
steps per drop and the CPU time of the preparation (this process, NUMBA_NUM_THREADS=1 is
the fair figure for one core). FIELD=VALUE: further PrepareConfig fields for every layer
(e.g. flow_detect=on). With SAVE_LAYERS=DIR in the environment each layer is also written to
DIR/GG_n{N}_a{alpha}_s{seed}_dt{dt}.nc (e.g. to measure the responses of the layers near
alpha_c).

``table``: per (N, alpha, variant: dt and the options other than flow_detect): layers, static fraction and its binomial standard error, and
over the static layers the mean +- standard error of phi, Z, |a2|, |a4|, CPU; then, for each
variant against today's (dt 0, no option of its own) on the seeds both ran: the difference of each statistic's means in units of
the combined standard error of the two means, and (paired) the mean difference in units of
the standard error of the paired differences, which is smaller where the same seed's two
layers stay correlated; the difference of the static fractions in units of their combined
standard error.
"""
import json
import math
import os
import sys
import time
from collections import defaultdict

import numpy as np

STATS = ("phi", "Z", "a2", "a4")


def one(n, alpha, seed, dt, extra):
    """Prepare and measure one layer; its record."""
    from incline.micro import analyse_layer
    from incline.prepare import PrepareConfig, prepare_layer
    cfg = PrepareConfig(**{"prep": "GG", "alpha": alpha, "n_grains": n, "seed": seed,
                           "aspect": 0.1667, "gg_dt_over_tc": dt, **extra})
    c = time.process_time()
    ds = prepare_layer(cfg)
    cpu = time.process_time() - c
    a = ds.attrs
    save = os.environ.get("SAVE_LAYERS")
    if save:
        from incline.io import write_netcdf
        os.makedirs(save, exist_ok=True)
        write_netcdf(ds, os.path.join(save, f"GG_n{n}_a{alpha:g}_s{seed}_dt{dt:g}.nc"))
    rec = dict(n=n, alpha=alpha, seed=seed, dt=dt, extra=extra, outcome=a["outcome"],
               phi=float(a["phi_bulk"]), Z=float(a["Z_bulk"]), cpu=round(cpu, 2),
               steps=float(a["info_drop_steps_mean"]), t_settle=float(a["info_t_settle"]))
    if a["outcome"] == "static":
        m = analyse_layer(ds)
        for k in (2, 4):
            rec[f"a{k}"] = float(np.hypot(m["fourier_a"].sel(harmonic=k), m["fourier_b"].sel(harmonic=k)))
    return rec


def _parse(v):
    try:
        return float(v)
    except ValueError:
        return v


def _variant(item):
    """'DT[+FIELD=VALUE...]' -> (dt, {field: value}): one variant of ``run``."""
    dt, *opts = item.split("+")
    return float(dt), {k: _parse(v) for k, v in (o.split("=", 1) for o in opts)}


def run(out, n, alphas, seeds, dts, extra):
    done = set()
    try:
        with open(out) as f:
            for line in f:
                r = json.loads(line)
                done.add((r["n"], r["alpha"], r["seed"], r["dt"], json.dumps(r["extra"], sort_keys=True)))
    except FileNotFoundError:
        pass
    from incline.prepare import PrepareConfig, prepare_layer
    prepare_layer(PrepareConfig(prep="GG", n_grains=100, aspect=0.5))   # compile, not timed
    for alpha in alphas:
        for seed in seeds:
            for dt, own in dts:   # interleaved: every variant sees the same machine load
                ex = {**extra, **own}
                if (n, alpha, seed, dt, json.dumps(ex, sort_keys=True)) in done:
                    continue
                rec = one(n, alpha, seed, dt, ex)
                with open(out, "a") as f:
                    f.write(json.dumps(rec) + "\n")
                print(json.dumps(rec), flush=True)


def _mse(v):
    v = np.asarray(v, float)
    if v.size == 0:
        return math.nan, math.nan
    return float(v.mean()), float(v.std(ddof=1) / math.sqrt(v.size)) if v.size > 1 else math.nan


def _label(r):
    """A record's variant: its gg_dt_over_tc, and its FIELD=VALUE options other than
    flow_detect (which does not change a static layer)."""
    ex = {k: v for k, v in r.get("extra", {}).items() if k != "flow_detect"}
    return (r["dt"],) + tuple(sorted((k, str(v)) for k, v in ex.items()))


def _name(label):
    return " ".join([f"dt {label[0]:g}"] + [f"{k}={v}" for k, v in label[1:]])


def table(paths):
    recs = [json.loads(line) for p in paths for line in open(p)]
    groups = defaultdict(dict)   # (n, alpha, variant) -> seed -> record
    for r in recs:
        groups[(r["n"], r["alpha"], _label(r))][r["seed"]] = r
    print("| N | alpha | variant | layers | static fraction | phi_bulk | Z_bulk | abs(a2) | abs(a4) | CPU per layer (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for (n, alpha, dt), by in sorted(groups.items()):
        rs = list(by.values())
        st = [r for r in rs if r["outcome"] == "static"]
        f = len(st) / len(rs)
        fse = math.sqrt(f * (1 - f) / len(rs))
        cells = []
        for s in STATS:
            m, e = _mse([r[s] for r in st if s in r])
            cells.append(f"{m:.4f} +- {e:.4f}")
        c, ce = _mse([r["cpu"] for r in rs])
        print(f"| {n} | {alpha:g} | {_name(dt)} | {len(rs)} | {f:.2f} +- {fse:.2f} | " + " | ".join(cells)
              + f" | {c:.1f} +- {ce:.1f} |")
    print()
    print("Against today's (gg_dt_over_tc 0, no other option), on the seeds both ran: each statistic's difference of"
          " means in units of the combined standard error of the two means, and (paired) the"
          " mean difference in units of the standard error of the paired differences (layers"
          " static in both); static fraction: difference / combined binomial standard error")
    print("| N | alpha | variant | pairs | phi | Z | abs(a2) | abs(a4) | static fraction | CPU ratio |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for (n, alpha, dt), by in sorted(groups.items()):
        ref = groups.get((n, alpha, (0.0,)))
        if dt == (0.0,) or not ref:
            continue
        seeds = sorted(set(by) & set(ref))
        cells = []
        for s in STATS:
            both = [k for k in seeds if by[k]["outcome"] == ref[k]["outcome"] == "static"
                    and s in by[k] and s in ref[k]]
            (ma, ea), (mb, eb) = _mse([by[k][s] for k in both]), _mse([ref[k][s] for k in both])
            m, e = _mse([by[k][s] - ref[k][s] for k in both])
            comb = f"{(ma - mb) / math.hypot(ea, eb):+.2f}" if ea > 0 or eb > 0 else "-"
            cells.append(f"{comb} (paired {m / e:+.2f})" if e and e > 0 else comb)
        fa = np.mean([by[k]["outcome"] == "static" for k in seeds])
        fb = np.mean([ref[k]["outcome"] == "static" for k in seeds])
        se = math.sqrt((fa * (1 - fa) + fb * (1 - fb)) / len(seeds))
        cells.append(f"{fa:.2f} vs {fb:.2f} ({(fa - fb) / se:+.2f})" if se > 0 else f"{fa:.2f} vs {fb:.2f}")
        ratio = sum(ref[k]["cpu"] for k in seeds) / sum(by[k]["cpu"] for k in seeds)
        print(f"| {n} | {alpha:g} | {_name(dt)} | {len(seeds)} | " + " | ".join(cells) + f" | {ratio:.2f}x |")


def main(argv):
    if argv[0] == "run":
        out, n, alphas, seeds, dts = argv[1], int(argv[2]), argv[3], argv[4], argv[5]
        extra = {k: _parse(v) for k, v in (a.split("=", 1) for a in argv[6:])}
        run(out, n, [float(a) for a in alphas.split(",")], [int(s) for s in seeds.split(",")],
            [_variant(d) for d in dts.split(",")], extra)
    elif argv[0] == "table":
        table(argv[1:])
    else:
        raise SystemExit(__doc__)


if __name__ == "__main__":
    main(sys.argv[1:])
