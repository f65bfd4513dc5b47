"""A synthetic summary dataset with every variable the figures read, for tests and for
looking at the figures without running the study. Its numbers are made up (smooth trends of
the right size, profiles from the orthotropic model); it says so in its ``title``."""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..io import attrs


def _layer(rng, L=24.0, rows=7, with_sliding=False):
    """A small jittered triangular packing on a row of fixed grains, with contacts."""
    xs, ys, rs, fx = [], [], [], []
    for i in range(int(L)):
        xs.append(i + 0.5); ys.append(0.0); rs.append(0.5); fx.append(1)
    for r in range(rows):
        for i in range(int(L)):
            xs.append(i + 0.5 * (r % 2) + rng.uniform(-0.05, 0.05))
            ys.append(0.9 + 0.87 * r)
            rs.append(rng.uniform(0.42, 0.5))
            fx.append(0)
    x, y, rad = np.array(xs), np.array(ys), np.array(rs)
    ci, cj = [], []
    for i in range(x.size):
        for j in range(i + 1, x.size):
            dx = x[j] - x[i]
            dx -= L * np.round(dx / L)
            if np.hypot(dx, y[j] - y[i]) < rad[i] + rad[j] + 0.12:
                ci.append(i); cj.append(j)
    ci, cj = np.array(ci), np.array(cj)
    depth = (y.max() - 0.5 * (y[ci] + y[cj])) / y.max()
    fn = rng.exponential(1.0, ci.size) * (0.3 + depth) * 3.0
    out = {"x": x, "y": y, "radius": rad, "fixed": np.array(fx, np.int8),
           "contact_i": ci, "contact_j": cj, "nx": np.ones(ci.size), "ny": np.zeros(ci.size),
           "fn": fn, "ft": 0.3 * fn}
    if with_sliding:
        out["quasi_sliding"] = (rng.uniform(size=ci.size) < 0.05).astype(np.int8)
    return out, float(y.max() + 0.5)


def synthetic_summary(seed=0, preps=("GG", "RL", "AV"), alphas=(0.0, 5.0, 10.0, 15.0, 20.0),
                      thetas=(0.0, -60.0, 60.0), with_profiles=True) -> xr.Dataset:
    from ..elastic import moduli_inverse, response_profiles

    rng = np.random.default_rng(seed)
    P, A = list(preps), np.array(alphas, float)
    nP, nA = len(P), len(A)
    t = np.linspace(-3, 3, 121)
    comps = ["nn", "tn", "tt"]
    tau_grid = np.arange(0.0, 180.0, 1.0)
    seeds = np.arange(2)
    ds = xr.Dataset(coords={
        "prep": ("prep", np.array(P, dtype=object)), "alpha": ("alpha", A, attrs("degree", "tilt")),
        "seed": ("seed", seeds), "theta": ("theta", np.array(thetas, float)),
        "component": ("component", comps), "t": ("t", t), "tau_grid": ("tau_grid", tau_grid),
        "n": ("n", (np.arange(20) + 0.5) / 20),
        "mobilisation": ("mobilisation", (np.arange(20) + 0.5) / 20),
        "psi": ("psi", np.arange(36) * 5.0), "psi_fit": ("psi_fit", np.arange(180) * 1.0),
        "lobe": ("lobe", [1, 2]), "trough": ("trough", [1, 2]),
        "scan_alpha": ("scan_alpha", np.array([19.0, 20.0, 21.0, 22.0])),
    })
    outcome = np.ones((nP, nA, seeds.size), np.int8)
    outcome[P.index("RL") if "RL" in P else 0, -1, :] = 0       # RL flows at the top angle
    ds["layer_outcome"] = (("prep", "alpha", "seed"), outcome)
    ds["n_static"] = (("prep", "alpha"), (outcome == 1).sum(-1))
    ds["n_flowing"] = (("prep", "alpha"), (outcome == 0).sum(-1))
    status = (ds["n_static"].values > 0).astype(np.int8)
    ds["fit_status"] = (("prep", "alpha"), status)
    ds["n_loads"] = (("prep", "alpha"), 24 * status)
    ds["n_layers_profiles"] = (("prep", "alpha"), 2 * status)
    x = A / 20.8
    fit = {}
    base = {"GG": (0.40, 0.80, 0.20), "RL": (0.30, 0.69, 0.23), "AV": (0.275, 0.71, 0.26)}
    for name in ("tau", "R", "T", "nu21", "G_over_E1", "E2_over_E1", "nu12"):
        fit[name] = np.full((nP, nA), np.nan)
    for i, p in enumerate(P):
        g0, e0, nu0 = base.get(p, (0.3, 0.7, 0.2))
        fit["G_over_E1"][i] = g0 * (1 - 0.35 * x)
        fit["E2_over_E1"][i] = e0 * (1 - 0.3 * x)
        fit["nu21"][i] = nu0 + 0.0 * x
        fit["tau"][i] = np.where(A < 9, 92.0, 66.0) if p == "GG" else 92.0 - 0.2 * A
    for i in range(nP):
        for j in range(nA):
            m = moduli_inverse(fit["G_over_E1"][i, j], fit["E2_over_E1"][i, j], fit["nu21"][i, j])
            fit["R"][i, j], fit["T"][i, j] = m["R"], m["T"]
            fit["nu12"][i, j] = fit["nu21"][i, j] / m["T"]
    for name, v in fit.items():
        v = np.where(status == 1, v, np.nan)
        ds[name] = (("prep", "alpha"), v, attrs("degree" if name == "tau" else "1", name))
        ds[f"{name}_stderr"] = (("prep", "alpha"), 0.04 * np.abs(v) + (1.5 if name == "tau" else 0))
    if with_profiles:
        sig = np.full((nP, nA, len(thetas), 3, t.size), np.nan)
        for i in range(nP):
            for j in range(nA):
                if status[i, j] != 1:
                    continue
                for k, th in enumerate(thetas):
                    pr = response_profiles(t, tau=fit["tau"][i, j], R=fit["R"][i, j],
                                           T=fit["T"][i, j], nu21=fit["nu21"][i, j], theta=th)
                    for c, comp in enumerate(comps):
                        sig[i, j, k, c] = pr[comp]
        noise = rng.normal(0, 0.03, sig.shape)
        dims5 = ("prep", "alpha", "theta", "component", "t")
        ds["sigma_fit"] = (dims5, sig)
        ds["sigma"] = (dims5, sig + noise)
        ds["sigma_std"] = (dims5, 0.15 + 0 * sig)
    dtau = np.full((nP, nA, tau_grid.size), np.nan)
    for i in range(nP):
        for j in range(nA):
            if status[i, j]:
                tb = fit["tau"][i, j]
                d = np.minimum(np.abs(tau_grid - tb), 180 - np.abs(tau_grid - tb))
                dtau[i, j] = 1.0 + 0.002 * d ** 1.5 + 0.3 * np.exp(-((tau_grid - 60) / 15) ** 2)
    ds["Delta_tau"] = (("prep", "alpha", "tau_grid"), dtau)
    ds["Delta_min"] = (("prep", "alpha"), np.nanmin(dtau, axis=-1))
    m = 21
    Rm = fit["R"][..., None] * np.linspace(0.5, 1.5, m)
    Tm = fit["T"][..., None] * np.linspace(0.5, 1.5, m)
    drt = 1.0 + ((Rm[..., :, None] / fit["R"][..., None, None] - 1) ** 2 * 8
                 + (Tm[..., None, :] / fit["T"][..., None, None] - 1) ** 2 * 20)
    ds["R_map"] = (("prep", "alpha", "R_index"), Rm)
    ds["T_map"] = (("prep", "alpha", "T_index"), Tm)
    ds["Delta_RT"] = (("prep", "alpha", "R_index", "T_index"), drt)
    # micro
    def arr(f):
        return np.array([[f(p, a) for a in A] for p in P], float)
    ds["Z"] = (("prep", "alpha"), arr(lambda p, a: 3.9 - (0.02 * a if p == "GG" else 0.003 * a)))
    ds["Z_star"] = ds["Z"] + 0.15
    ds["mobilisation_mean"] = (("prep", "alpha"), arr(lambda p, a: 0.25 + (0.004 if p == "GG" else 0.01) * a))
    ds["S"] = (("prep", "alpha"), arr(lambda p, a: 1.4 - 0.015 * a * (1.3 if p == "AV" else 1)))
    for v in ("Z", "Z_star", "mobilisation_mean", "S"):
        ds[f"{v}_std"] = 0.02 + 0 * ds[v]
    mob = ds["mobilisation"].values
    pdf = np.array([[np.exp(-mob / (0.2 + 0.01 * a)) + (0.08 * a / 20 * (mob > 0.95) if p == "AV" else 0)
                     for a in A] for p in P])
    ds["mobilisation_pdf"] = (("prep", "alpha", "mobilisation"), pdf / pdf.mean(-1, keepdims=True))
    psi = np.radians(ds["psi"].values)
    psif = np.radians(ds["psi_fit"].values)
    def ppsi(ang, a, p):
        shift = np.radians(0.5 * a)
        amp = 0.5 if p == "GG" else 0.2
        return (1 + amp * np.cos(4 * (ang - np.radians(30) - shift)) + 0.15 * np.cos(2 * (ang - shift))) / np.pi * np.pi / 180
    ds["P_psi"] = (("prep", "alpha", "psi"), np.array([[ppsi(psi, a, p) * (1 + rng.normal(0, 0.05, psi.size)) for a in A] for p in P]))
    ds["P_psi_fit"] = (("prep", "alpha", "psi_fit"), np.array([[ppsi(psif, a, p) for a in A] for p in P]))
    ds["psi_lobe"] = (("prep", "alpha", "lobe"), np.array([[[30 + 0.5 * a, 120 + 0.5 * a] for a in A] for _ in P]))
    ds["psi_trough"] = (("prep", "alpha", "trough"), np.array([[[75 + 0.5 * a, 165 + 0.5 * a] for a in A] for _ in P]))
    # alpha_c
    ds["alpha_c"] = ("prep", np.array([20.8 if p != "RL" else np.nan for p in P]))
    ds["alpha_c_width"] = ("prep", np.array([0.5 if p != "RL" else np.nan for p in P]))
    ds["static_fraction"] = (("prep", "scan_alpha"), np.array([[1, 0.8, 0.2, 0] for _ in P], float))
    # picture layers
    lay, top = _layer(rng)
    for k, v in lay.items():
        dim = "snap_grain" if k in ("x", "y", "radius", "fixed") else "snap_contact"
        ds[f"snap_{k}"] = (dim, v)
    ds["snap_phi_profile"] = ("n", 0.82 - 0.3 * np.exp(-ds["n"].values / 0.05))
    ds["snap_Z_profile"] = ("n", 3.9 - 2.0 * np.exp(-ds["n"].values / 0.08))
    lay, _ = _layer(rng, with_sliding=True)
    for k, v in lay.items():
        dim = "slide_grain" if k in ("x", "y", "radius", "fixed") else "slide_contact"
        ds[f"slide_{k}"] = (dim, v)
    ds.attrs.update({"title": "SYNTHETIC summary (made-up numbers, for tests)", "scale": "synthetic",
                     "snap_prep": "GG", "snap_alpha": 0.0, "snap_seed": 0, "snap_L": 24.0,
                     "snap_h": top, "slide_prep": "AV", "slide_alpha": 20.0, "slide_seed": 0,
                     "slide_L": 24.0, "slide_epsilon": 0.01})
    ds.attrs["kind"] = "Summary"
    return ds
