"""Why the load grains are not taken in the top layer: the linear solve's own Coulomb
diagnostics for F0 = 1 <m> g against the depth of the load grain.

    python benchmarks/response_load_depth.py LAYER.nc [LAYER.nc ...] [--seeds K] [--F0 F]

For every layer and every depth band (top of the grain below the local surface, <d>;
``top`` is the former rule, ``surface_tol = 0.5``) the loads of K seeds (12 per seed) are
solved at theta = 0, -60, 60. Per band and theta it prints the number of (load) solves,
the fraction of them with at least one contact pushed past the Coulomb cone
(``n_would_slip > 0``) or opened (``n_would_open > 0``), the mean counts, the mean
overshoot near the load (``near_excess``, <m> g: over the contacts whose midpoint lies
within ``NEAR`` = 2.5 <d> of the load centre, the sum of ``max(0, |ft + dft| - mu (fn +
dfn))`` for sticking contacts and ``max(0, -(fn + dfn))``), and the mean depth of the load
grain's centre below the layer's surface (<d>). Linear solves only:
seconds per layer.
"""
from __future__ import annotations

import argparse

import numpy as np

from incline.io import read_netcdf
from incline.response.api import _with_frame
from incline.response.linear import LinearResponse
from incline.response.loads import choose_load_grains

BANDS = ("top", (0.0, 1.0), (1.0, 2.0), (1.5, 3.0), (2.0, 3.0), (3.0, 4.0), (4.0, 6.0))
THETAS = (0.0, -60.0, 60.0)
NEAR = 2.5   # <d>


def band_name(b):
    return "top (surface_tol 0.5)" if b == "top" else f"[{b[0]:g}, {b[1]:g}]"


def choose(ds, band, seed):
    if band == "top":
        return choose_load_grains(ds, 12, seed, surface_tol=0.5)
    return choose_load_grains(ds, 12, seed, depth_min=band[0], depth_max=band[1])


def near_excess(lr, ds, g, ch):
    """Overshoot past the cone and below zero normal force near each load (G, T)."""
    x, y, L = ds["x"].values, ds["y"].values, float(ds.attrs["L"])
    dx = x[lr.cj] - x[lr.ci]
    mx = x[lr.ci] + 0.5 * (dx - L * np.rint(dx / L)); my = 0.5 * (y[lr.ci] + y[lr.cj])
    fn1 = lr.fn + ch["dfn_spring"]; ft1 = lr.ft + ch["dft_spring"]
    ex = (np.where(~lr.sliding, np.maximum(0.0, np.abs(ft1) - lr.mu * np.maximum(fn1, 0.0)), 0.0)
          + np.maximum(0.0, -fn1))
    rx = np.mod(mx[None, :] - x[g][:, None] + L / 2, L) - L / 2
    near = np.hypot(rx, my[None, :] - y[g][:, None]) < NEAR          # (G, C)
    return (ex * near[:, None, :]).sum(axis=-1)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("layers", nargs="+")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--F0", type=float, default=1.0)
    a = ap.parse_args(argv)
    print("layer\tband\ttheta\tsolves\tfrac_slip\tfrac_open\tmean_slip\tmean_open\tnear_excess\tcentre_depth")
    for path in a.layers:
        ds = _with_frame(read_netcdf(path))
        name = f"{ds.attrs['prep']} alpha={ds.attrs['alpha']:g} N={ds.sizes['grain']}"
        lr = LinearResponse(ds)
        for band in BANDS:
            g = np.unique(np.concatenate([choose(ds, band, s) for s in range(a.seeds)]))
            ch, _, _ = lr.point_loads(g, THETAS, a.F0)
            opened, slip = lr.violations(ch)           # (G, T)
            ne = near_excess(lr, ds, g, ch)
            dep = float(ds.attrs["y_surface"]) - ds["y"].values[g]
            for m, th in enumerate(THETAS):
                print(f"{name}\t{band_name(band)}\t{th:g}\t{g.size}\t{(slip[:, m] > 0).mean():.2f}\t"
                      f"{(opened[:, m] > 0).mean():.2f}\t{slip[:, m].mean():.1f}\t"
                      f"{opened[:, m].mean():.1f}\t{ne[:, m].mean():.3f}\t{dep.mean():.2f}", flush=True)


if __name__ == "__main__":
    main()
