"""Cross-check of the two response methods on prepared layers: DEM relaxation (dynamic)
against the linear solve, on the same load grains (issue 5).

    python benchmarks/response_crosscheck.py N [--preps RL GG AV] [--alphas 0 RL=15 GG=24 AV=19]
        [--loads 6] [--seed 1] [--thetas 0 -60 60] [--F0 1] [--layers DIR] [--per-load]
        [--depth MIN MAX | --surface-tol S] [--ramp T] [--geometry baseline|own]
        [--slip-iterations K] [--method linear|incremental]

``--alphas``: a number applies to every preparation, ``PREP=ALPHA`` to that one only.
Layers are prepared with ``incline.prepare`` (seed ``--seed``) and cached in ``--layers``
(default ``$TMPDIR/incline_crosscheck``); a layer that comes out ``flowing`` is reported
and skipped. The loads are the package default (:func:`incline.response.loads.
choose_load_grains`: ``--loads`` grains from the layer's seed), the same for both methods.

Per (layer, theta), the figure is ``max over t of |sigma_dyn - sigma_lin| h / F0`` divided by
the peak over t of the linear ``|sigma_nn| h / F0`` of the same load and theta, per
component (nn, tn, tt): the largest over the loads (``load``) and that of the mean profile
over the loads (``mean``); then the sum rules of both methods (range over the loads;
expected cos theta and sin theta), the dynamic counts summed over the loads (contacts
opened, closed, newly at the Coulomb limit; relaxations not static), and the linear
diagnostics (loads with a contact the linear response would push past the cone / open).
With ``--half``, the same figures for the dynamic responses at F0 and F0/2 (each divided by
its force): how far the DEM relaxation itself is from linear at that F0.
"""
from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from incline.io import read_netcdf
from incline.response.api import respond

DEFAULT_ALPHAS = ("0", "RL=15", "GG=24", "AV=19")


def parse_alphas(items, preps):
    out = {p: [] for p in preps}
    for it in items:
        if "=" in it:
            p, a = it.split("=")
            if p in out:
                out[p].append(float(a))
        else:
            for p in preps:
                out[p].append(float(it))
    return out


def layer(prep, alpha, N, seed, cache: Path):
    from incline.prepare import PrepareConfig
    from incline.prepare.api import prepare_to_file
    p = cache / f"{prep}_a{alpha:g}_N{N}_s{seed}.nc"
    if not p.exists():
        t0 = time.perf_counter()
        prepare_to_file(PrepareConfig(prep=prep, alpha=alpha, n_grains=N, seed=seed), p)
        print(f"# prepared {p.name} in {time.perf_counter() - t0:.0f} s", flush=True)
    return read_netcdf(p)


def figures(dyn, lin):
    """(per-load worst (3,), mean-profile (3,), per-load (G, 3)) for one theta:
    max_t |dyn - lin| / peak_t |lin_nn|; arrays (load, component, t). Loads whose profile
    is NaN in either (the incremental path found no quasi-static branch to F0) are left
    out of the worst and of the means; their per-load figure is NaN."""
    d, l = dyn, lin
    ok = np.isfinite(d).all(axis=(1, 2)) & np.isfinite(l).all(axis=(1, 2))
    per = np.full((d.shape[0], d.shape[1]), np.nan)
    per[ok] = np.abs(d[ok] - l[ok]).max(axis=-1) / np.abs(l[ok][:, :1, :]).max(axis=-1)
    dm, lm = d[ok].mean(axis=0), l[ok].mean(axis=0)
    mean = np.abs(dm - lm).max(axis=-1) / np.abs(lm[0]).max()
    return per[ok].max(axis=0), mean, per


def crosscheck(ds, loads, thetas, F0, per_load=False, half=False, ramp=None, geometry="baseline",
               slip_iterations=0, method="linear"):
    t0 = time.perf_counter()
    lin = respond(ds, thetas, load_grains=loads, method=method, F0=F0,
                  slip_iterations=slip_iterations)
    t1 = time.perf_counter()
    dyn = respond(ds, thetas, load_grains=loads, method="dynamic", F0=F0, ramp_time=ramp,
                  dynamic_geometry=geometry)
    t2 = time.perf_counter()
    dh = respond(ds, thetas, load_grains=loads, method="dynamic", F0=0.5 * F0,
                 ramp_time=ramp, dynamic_geometry=geometry) if half else None
    name = f"{ds.attrs['prep']}\t{float(ds.attrs['alpha']):g}\t{ds.sizes['grain']}\t{float(ds.attrs['h']):.2f}"
    rows = []
    for m, th in enumerate(lin.theta.values):
        worst, mean, per = figures(dyn.sigma.values[:, m], lin.sigma.values[:, m])
        sl, sd = lin.sum_nn.values[:, m], dyn.sum_nn.values[:, m]
        tl, td = lin.sum_tn.values[:, m], dyn.sum_tn.values[:, m]
        cnt = {k: int(dyn[k].values[:, m].sum()) for k in ("n_opened", "n_closed", "n_slid")}
        notstatic = int((dyn["static"].values[:, m] == 0).sum())
        if "n_would_slip" in lin:
            ws = int((lin.n_would_slip.values[:, m] > 0).sum())
            wo = int((lin.n_would_open.values[:, m] > 0).sum())
        else:    # incremental: loads with a contact that slid / opened on the path
            ws = int((lin.n_slid.values[:, m] > 0).sum()); wo = int((lin.n_opened.values[:, m] > 0).sum())
        pct = lambda a: "/".join(f"{100 * v:.1f}" for v in a)
        rng = lambda a: f"{np.nanmin(a):.3f}..{np.nanmax(a):.3f}"
        n_ok = int(np.isfinite(lin.sigma.values[:, m]).all(axis=(1, 2)).sum())
        rows.append(f"{name}\t{th:g}\t{n_ok}\t{pct(worst)}\t{pct(mean)}\t{rng(sl)}\t{rng(sd)}\t"
                    f"{rng(tl)}\t{rng(td)}\t{cnt['n_opened']}/{cnt['n_closed']}/{cnt['n_slid']}\t"
                    f"{notstatic}\t{ws}/{wo}")
        if half:
            hw, hm, _ = figures(dyn.sigma.values[:, m], dh.sigma.values[:, m])
            rows[-1] += f"\t{pct(hw)}\t{pct(hm)}"
        if per_load:
            for g, grain in enumerate(loads):
                rows.append(f"#   load {int(grain)} depth {float(lin.load_depth.values[g]):.2f}: "
                            f"{pct(per[g])} %, dyn opened/closed/slid "
                            f"{int(dyn.n_opened.values[g, m])}/{int(dyn.n_closed.values[g, m])}/"
                            f"{int(dyn.n_slid.values[g, m])}, " + (
                                f"lin would slip/open {int(lin.n_would_slip.values[g, m])}/"
                                f"{int(lin.n_would_open.values[g, m])}" if "n_would_slip" in lin else
                                f"path slid/opened {int(lin.n_slid.values[g, m])}/"
                                f"{int(lin.n_opened.values[g, m])}, status "
                                f"{int(lin.path_status.values[g, m])}"))
    depth = lin.load_depth.values
    rows.append(f"# load centres {depth.min():.2f}..{depth.max():.2f} <d> below the surface "
                f"({depth.min() / float(ds.attrs['h']):.3f}..{depth.max() / float(ds.attrs['h']):.3f} h); "
                f"linear {t1 - t0:.1f} s, dynamic {t2 - t1:.1f} s for {len(loads)} loads x {len(thetas)} angles")
    return rows


HEADER = ("prep\talpha\tN\th\ttheta\tloads\tload max % (nn/tn/tt)\tmean % (nn/tn/tt)\t"
          "sum_nn lin\tsum_nn dyn\tsum_tn lin\tsum_tn dyn\tdyn opened/closed/slid\t"
          "dyn not static\tlin loads slip/open")
HALF = "\tdyn F0 vs F0/2 load max %\tmean %"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("N", type=int)
    ap.add_argument("--preps", nargs="+", default=["RL", "GG", "AV"])
    ap.add_argument("--alphas", nargs="+", default=list(DEFAULT_ALPHAS))
    ap.add_argument("--loads", type=int, default=6)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--thetas", type=float, nargs="+", default=[0.0, -60.0, 60.0])
    ap.add_argument("--F0", type=float, default=1.0)
    ap.add_argument("--layers", default=os.path.join(tempfile.gettempdir(), "incline_crosscheck"))
    ap.add_argument("--per-load", action="store_true")
    ap.add_argument("--half", action="store_true",
                    help="also the dynamic response at F0/2: its difference from that at F0 "
                         "(both divided by their force), same figures: the DEM's own nonlinearity")
    ap.add_argument("--ramp", type=float, default=None,
                    help="dynamic method: the load grows in RAMP_STEPS equal steps over this "
                         "simulated time before the relaxation (default: the package's "
                         "RAMP_TIME; 0: applied at once)")
    ap.add_argument("--slip-iterations", type=int, default=0,
                    help="linear method: Coulomb active-set correction, at most this many re-solves")
    ap.add_argument("--method", choices=["linear", "incremental"], default="linear",
                    help="the solve compared with the DEM: the linear response (default) or the "
                         "incremental Coulomb path (incline.response.incremental)")
    ap.add_argument("--geometry", choices=["baseline", "own"], default="baseline",
                    help="dynamic method: force changes on the baseline geometry (default), "
                         "or stress after minus before, each with its own geometry")
    ap.add_argument("--depth", type=float, nargs=2, default=None, metavar=("MIN", "MAX"),
                    help="band of the load grains' top below the local surface, <d> "
                         "(default: the package's, LOAD_DEPTH_MIN..LOAD_DEPTH_MAX)")
    ap.add_argument("--surface-tol", type=float, default=None,
                    help="the former rule instead: top layer of grains within this of the bin's top")
    a = ap.parse_args(argv)
    cache = Path(a.layers); cache.mkdir(parents=True, exist_ok=True)
    from incline.response.loads import choose_load_grains
    print(HEADER + (HALF if a.half else ""), flush=True)
    for prep, alphas in parse_alphas(a.alphas, a.preps).items():
        for alpha in alphas:
            ds = layer(prep, alpha, a.N, a.seed, cache)
            if ds.attrs["outcome"] != "static":
                print(f"# {prep} alpha={alpha:g} N={a.N}: {ds.attrs['outcome']}, skipped", flush=True)
                continue
            kw = {} if a.depth is None else {"depth_min": a.depth[0], "depth_max": a.depth[1]}
            loads = choose_load_grains(ds, a.loads, int(ds.attrs["seed"]),
                                       surface_tol=a.surface_tol, **kw)
            for r in crosscheck(ds, loads, a.thetas, a.F0, a.per_load, a.half, a.ramp, a.geometry,
                                 a.slip_iterations, a.method):
                print(r, flush=True)


if __name__ == "__main__":
    main()
