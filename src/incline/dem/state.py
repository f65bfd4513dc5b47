"""Saving and loading the full DEM state, and the Layer dataset of a packing.

The state file (netCDF through xarray) holds everything a restart needs to follow the
same trajectory bit for bit: positions, velocities, spins, image counters, radii, masses,
fixed flags, the last computed forces and torques (they enter the next half kick), the
tangential springs of every pair with a non-zero spring, time, step, external forces,
the contact-model inputs, alpha, L and the box limits.
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..io import attrs, read_netcdf, write_netcdf
from ..layer import make_layer_dataset
from .engine import Simulation
from .params import ContactModel

_GRAIN_VARS = {
    "x": ("length", "position along the slope, wrapped into [0, L)"),
    "y": ("length", "height above the substrate line"),
    "vx": ("1", "velocity along x, <d>/sqrt(<d>/g)"),
    "vy": ("1", "velocity along y, <d>/sqrt(<d>/g)"),
    "w": ("1", "spin (counter-clockwise), 1/sqrt(<d>/g)"),
    "radius": ("length", "grain radius"),
    "mass": ("mass", "grain mass"),
    "fx": ("force", "net force along x at the last evaluation"),
    "fy": ("force", "net force along y at the last evaluation"),
    "tq": ("1", "net torque at the last evaluation, <m> g <d>"),
    "extfx": ("force", "external force along x"),
    "extfy": ("force", "external force along y"),
}


def state_dataset(sim: Simulation, **extra_attrs) -> xr.Dataset:
    data = {k: ("grain", getattr(sim, k), attrs(u, ln)) for k, (u, ln) in _GRAIN_VARS.items()}
    data["fixed"] = ("grain", sim.fixed.astype(np.int8), attrs("1", "1 for fixed substrate grains"))
    data["img"] = ("grain", sim.img, attrs("1", "periodic image counter along x"))
    si, sj, sxi = sim.springs()
    data["spring_i"] = ("spring", si, attrs("1", "first grain of a tangential spring"))
    data["spring_j"] = ("spring", sj, attrs("1", "second grain of a tangential spring"))
    data["spring_xi"] = ("spring", sxi, attrs("length", "tangential spring elongation"))
    m = sim.model
    if sim.rolling:
        data["spring_xr"] = ("spring", sim.rolling_springs(), attrs("length", "rolling displacement"))
    a = dict(kind="incline-dem-state", L=sim.L, alpha=sim.alpha, time=sim.time, step=int(sim.step),
             kn=m.kn, kt_over_kn=m.kt_over_kn, mu=m.mu, restitution=m.restitution,
             dt_over_tc=m.dt_over_tc, skin=sim.skin, y_lo=sim.y_lo, y_hi=sim.y_hi,
             max_overlap_frac=sim.max_overlap_frac)
    a.update(rolling_attrs(m))
    a.update(extra_attrs)
    return xr.Dataset(data, attrs=a)


def rolling_attrs(model) -> dict:
    """The rolling-resistance attributes of a state or Layer file: none without it (files
    of the model without rolling resistance stay as they were), else rolling_friction
    and the rolling stiffness kr."""
    if not model.rolling_friction > 0:
        return {}
    return dict(rolling_friction=float(model.rolling_friction), kr=float(model.kr))


def model_from_attrs(a) -> ContactModel:
    """The ContactModel of a state or Layer file's attributes (older files: defaults)."""
    kt_over_kn = a["kt_over_kn"] if "kt_over_kn" in a else a["kt"] / a["kn"]
    return ContactModel(kn=a["kn"], kt_over_kn=kt_over_kn, mu=a["mu"],
                        restitution=a.get("restitution", 0.5),
                        dt_over_tc=a.get("dt_over_tc", 0.02),
                        rolling_friction=float(a.get("rolling_friction", 0.0)))


def save_state(sim: Simulation, path, config=None, **extra_attrs):
    return write_netcdf(state_dataset(sim, **extra_attrs), path, config=config)


def simulation_from_state(ds: xr.Dataset) -> Simulation:
    a = ds.attrs
    model = model_from_attrs(a)
    v = lambda k: ds[k].values
    sim = Simulation(v("x"), v("y"), v("radius"), v("mass"), v("fixed"), a["L"], model,
                     a["alpha"], v("vx"), v("vy"), v("w"), a["skin"], a["y_lo"], a["y_hi"],
                     a["max_overlap_frac"])
    # exact restore (Simulation wraps x with np.mod, which is the identity on [0, L))
    sim.x[:] = v("x")
    sim.img[:] = v("img")
    sim.extfx[:] = v("extfx")
    sim.extfy[:] = v("extfy")
    # springs, then pair forces for contacts(); the net forces are restored next
    sim.set_springs(v("spring_i"), v("spring_j"), v("spring_xi"),
                    v("spring_xr") if "spring_xr" in ds else None)
    sim.fx[:] = v("fx")
    sim.fy[:] = v("fy")
    sim.tq[:] = v("tq")
    sim.time = float(a["time"])
    sim.step = int(a["step"])
    return sim


def load_state(path) -> Simulation:
    return simulation_from_state(read_netcdf(path))


def layer_dataset(sim: Simulation, *, prep: str, seed: int, outcome: str, **extra_attrs) -> xr.Dataset:
    """The Layer dataset of docs/conventions.md for the current state (contacts in overlap)."""
    c = sim.contacts()
    m = sim.model
    extra_vars = {
        "vx": ("grain", sim.vx.copy(), attrs("1", "velocity along x, <d>/sqrt(<d>/g)")),
        "vy": ("grain", sim.vy.copy(), attrs("1", "velocity along y, <d>/sqrt(<d>/g)")),
        "w": ("grain", sim.w.copy(), attrs("1", "spin, 1/sqrt(<d>/g)")),
        "img": ("grain", sim.img.copy(), attrs("1", "periodic image counter along x")),
        "xi": ("contact", c["xi"], attrs("length", "tangential spring elongation")),
        "delta": ("contact", c["delta"], attrs("length", "overlap")),
    }
    if sim.rolling:
        extra_vars["mr"] = ("contact", c["mr"], attrs("force*length", "rolling moment, torque on j "
                                                      "(-mr on i), <m> g <d>"))
        extra_vars["xr"] = ("contact", c["xr"], attrs("length", "rolling displacement"))
    return make_layer_dataset(
        sim.x, sim.y, sim.radius, sim.mass, sim.fixed, c["i"], c["j"], c["nx"], c["ny"],
        c["fn"], c["ft"], alpha=sim.alpha, mu=m.mu, kn=m.kn, kt=m.kt, L=sim.L, dt=sim.dt,
        seed=seed, prep=prep, outcome=outcome, extra_vars=extra_vars,
        restitution=m.restitution, t_c=m.t_c, zeta=m.zeta, time=sim.time, step=int(sim.step),
        skin=sim.skin, y_lo=sim.y_lo, y_hi=sim.y_hi, kt_over_kn=m.kt_over_kn,
        dt_over_tc=m.dt_over_tc, max_overlap_frac=sim.max_overlap_frac, **rolling_attrs(m),
        **extra_attrs)


def simulation_from_layer(ds: xr.Dataset) -> Simulation:
    """Rebuild a Simulation from a Layer dataset (springs restored from ``xi``)."""
    a = ds.attrs
    model = model_from_attrs(a)
    v = lambda k: ds[k].values
    get = lambda k: v(k) if k in ds else None
    sim = Simulation(v("x"), v("y"), v("radius"), v("mass"), v("fixed"), a["L"], model, a["alpha"],
                     get("vx"), get("vy"), get("w"), a.get("skin", 0.25), a.get("y_lo"),
                     a.get("y_hi"), a.get("max_overlap_frac", 0.2))
    if "xi" in ds:
        sim.set_springs(v("contact_i"), v("contact_j"), v("xi"), get("xr"))
    if "img" in ds:
        sim.img[:] = v("img")
    sim.time = float(a.get("time", 0.0))
    sim.step = int(a.get("step", 0))
    return sim
