"""Export of a DEM state or Layer to the tools users already have: LAMMPS and OVITO.

LAMMPS (:func:`write_lammps`): a data file (``atom_style sphere``, 2D) and an input script
``in.incline`` that continues the run with the same contact model. Everything is in
LAMMPS ``units lj`` with our reduced units (<d> = <m> = g = 1), so numbers carry over.

* Atoms: id = grain index + 1; type 1 = mobile grain, type 2 = fixed substrate grain.
  The data file's density column is the mass per unit *area*, m / (pi r^2) (LAMMPS's
  ``set density/disc`` semantics). ``read_data`` of LAMMPS 2025.7 computes sphere masses
  (4/3 pi r^3 rho) even with ``dimension 2``, so the script converts them with
  ``set group all density/disc v_rho_area``: masses then equal ours to round-off and
  ``fix nve/sphere disc`` uses the disc moment of inertia m r^2 / 2.
* Positions, velocities and spins are written with 17 significant digits (exact round trip).
  Tangential springs cannot be handed over: LAMMPS reads no contact history from a data file,
  so every spring restarts at zero (a static layer re-mobilises its friction in the first
  steps and may settle by a tiny amount).
* Box: periodic x in [0, L); y ``fm`` (fixed bottom at the state's ``y_lo``, shrink-wrapped
  top with the state's ``y_hi`` as minimum: a grain thrown up is not lost); z periodic, as
  LAMMPS requires in 2D. Gravity ``fix gravity 1.0 vector sin(alpha) -cos(alpha) 0``,
  ``fix nve/sphere disc`` on mobile grains, ``fix enforce2d``, ``fix freeze`` on the
  substrate (so that a contact with it uses the mobile grain's mass as m_eff, as ours
  does; its neighbour pairs with itself are excluded), same time step, neighbour skin =
  our Verlet skin, rebuilt when needed.

Contact model, two choices (``pair=``):

``"hooke/history"`` (default; ``pair_style gran/hooke/history Kn Kt gamma_n 0 mu 0
limit_damping``): Kn = kn, Kt = kt, xmu = mu, no tangential damping (dampflag 0), normal
force clamped at zero (``limit_damping``), as ours. LAMMPS's normal damping is
-m_eff gamma_n v_n with ONE gamma_n per unit effective mass for every pair, while ours is
-2 zeta sqrt(kn m_eff) v_n (the same restitution for every pair). We set
gamma_n = 2 zeta sqrt(kn / m_ref) with m_ref = 1/2 (two mean grains): the reference pair has
the configured restitution, other pairs have damping ratio zeta sqrt(m_eff / m_ref), i.e. a
restitution that varies with the pair's masses. The script's header reports the range over
the layer's pairs. Elastic forces (and so static equilibria) are identical.

``"granular"`` (``pair_style granular`` with ``hooke kn e* tangential linear_history kt 0 mu
damping tsuji limit_damping``): Tsuji damping is -alpha(e*) sqrt(m_eff kn) v_n for a Hooke
contact, which is exactly our form; e* is chosen so that LAMMPS's polynomial alpha(e*) equals
our 2 zeta (:func:`tsuji_input_for`); e* is a parameter, not the restitution. This one matches
our damping for every pair; its tangential history is rotated keeping its length, as ours.
With rolling resistance (mu_r > 0) it adds ``rolling sds kr 0 mu_r`` (our rolling law, no
rolling dashpot; docs/dem.md "Rolling resistance"); gran/hooke/history has no rolling model
and refuses such a state.
"""
from __future__ import annotations

import ctypes
import math
from pathlib import Path

import numpy as np
import xarray as xr

from .engine import Simulation
from .params import M_EFF_REF, clamped_collision

PAIR_STYLES = ("hooke/history", "granular")
DATA_NAME = "layer.data"
SCRIPT_NAME = "in.incline"
TYPE_MOBILE = 1
TYPE_FIXED = 2


# ---------------------------------------------------------------------------- inputs
def as_simulation(obj) -> Simulation:
    """A Simulation from a Simulation, a state or Layer dataset, or a netCDF path."""
    from .state import simulation_from_layer, simulation_from_state
    from ..io import read_netcdf
    from ..layer import validate_layer
    if isinstance(obj, Simulation):
        return obj
    if isinstance(obj, (str, Path)):
        p = Path(obj)
        if not p.is_file():
            raise ValueError(f"{p}: no such file (expected a Layer or state netCDF file)")
        try:
            obj = read_netcdf(p)
        except (OSError, ValueError) as exc:
            raise ValueError(f"{p}: not a readable netCDF file ({exc})") from exc
    if not isinstance(obj, xr.Dataset):
        raise ValueError(f"cannot export a {type(obj).__name__}: give a Simulation, a Layer or "
                         "state dataset, or the path of one")
    if obj.attrs.get("kind") == "incline-dem-state":
        return simulation_from_state(obj)
    validate_layer(obj)
    return simulation_from_layer(obj)


def _g(v) -> str:
    """Shortest exact decimal of a float (round-trips through strtod)."""
    return repr(float(v))


# ---------------------------------------------------------------------------- LAMMPS
def gamma_n_hooke(sim: Simulation) -> float:
    """gran/hooke/history's gamma_n (per unit effective mass) matching the reference pair."""
    return sim.model.eta(M_EFF_REF) / M_EFF_REF


def tsuji_alpha(e: float) -> float:
    """LAMMPS's Tsuji damping prefactor alpha(e) (same polynomial, same evaluation order)."""
    d = 1.2728 - 4.2783 * e + 11.087 * (e * e)
    d += -22.348 * (e * e * e) + 27.467 * (e * e * e * e)
    d += -18.022 * (e * e * e * e * e) + 4.8218 * (e * e * e * e * e * e)
    return d


def tsuji_input_for(two_zeta: float) -> float:
    """e* in [0, 1] with tsuji_alpha(e*) = 2 zeta (alpha decreases from 1.2728 to ~3e-4)."""
    lo, hi = 0.0, 1.0
    if not tsuji_alpha(hi) <= two_zeta <= tsuji_alpha(lo):
        raise ValueError(f"damping 2 zeta = {two_zeta:.4g} outside the range of LAMMPS's Tsuji "
                         f"model [{tsuji_alpha(hi):.3g}, {tsuji_alpha(lo):.4g}]; use pair='hooke/history'")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if tsuji_alpha(mid) > two_zeta:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _pair_meff_range(sim: Simulation):
    """(min, max) effective mass over the pairs now in contact (m_ref if none)."""
    c = sim.contacts()
    if c["i"].size == 0:
        return M_EFF_REF, M_EFF_REF
    mi, mj = sim.mass[c["i"]], sim.mass[c["j"]]
    fi, fj = sim.fixed[c["i"]] == 1, sim.fixed[c["j"]] == 1
    me = np.where(fi, mj, np.where(fj, mi, mi * mj / (mi + mj)))
    return float(me.min()), float(me.max())


def pair_commands(sim: Simulation, pair: str = "hooke/history") -> list[str]:
    """The pair_style / pair_coeff lines of our contact model in LAMMPS."""
    m = sim.model
    if pair == "hooke/history" and m.rolling_friction > 0:
        raise ValueError(f"rolling_friction = {m.rolling_friction}: LAMMPS gran/hooke/history has "
                         "no rolling resistance; use pair='granular'")
    if pair == "hooke/history":
        return [f"pair_style gran/hooke/history {_g(m.kn)} {_g(m.kt)} {_g(gamma_n_hooke(sim))} 0.0 "
                f"{_g(m.mu)} 0 limit_damping",
                "pair_coeff * *"]
    if pair == "granular":
        e_star = tsuji_input_for(2.0 * m.zeta)
        rolling = (f"rolling sds {_g(m.kr)} 0.0 {_g(m.rolling_friction)} "
                   if m.rolling_friction > 0 else "")
        return ["pair_style granular",
                f"pair_coeff * * hooke {_g(m.kn)} {_g(e_star)} tangential linear_history "
                f"{_g(m.kt)} 0.0 {_g(m.mu)} damping tsuji {rolling}limit_damping"]
    raise ValueError(f"LAMMPS pair style {pair!r} unknown; allowed: {PAIR_STYLES}")


def lammps_data(sim: Simulation) -> str:
    """The LAMMPS data file (atom_style sphere) of the state; see the module docstring."""
    n = sim.n
    ylo, yhi = box_y(sim)
    rho = sim.mass / (math.pi * sim.radius ** 2)
    typ = np.where(sim.fixed == 1, TYPE_FIXED, TYPE_MOBILE)
    lines = [f"incline DEM state, t = {_g(sim.time)} (step {sim.step}), alpha = {_g(sim.alpha)} deg; "
             "density column = mass per unit area (apply set density/disc, see in.incline)",
             "", f"{n} atoms", "2 atom types", "",
             f"0.0 {_g(sim.L)} xlo xhi", f"{_g(ylo)} {_g(yhi)} ylo yhi", "-0.5 0.5 zlo zhi", "",
             "Atoms # sphere", ""]
    for k in range(n):
        lines.append(f"{k + 1} {typ[k]} {_g(2 * sim.radius[k])} {_g(rho[k])} "
                     f"{_g(sim.x[k])} {_g(sim.y[k])} 0.0")
    lines += ["", "Velocities", ""]
    for k in range(n):
        lines.append(f"{k + 1} {_g(sim.vx[k])} {_g(sim.vy[k])} 0.0 0.0 0.0 {_g(sim.w[k])}")
    return "\n".join(lines) + "\n"


def box_y(sim: Simulation):
    """(ylo, yhi) of the LAMMPS box: the state's box limits, widened to hold every grain."""
    ylo = min(sim.y_lo, float(np.min(sim.y - sim.radius)) - 1.0)
    yhi = max(sim.y_hi, float(np.max(sim.y + sim.radius)) + 1.0)
    return ylo, yhi


def lammps_setup(sim: Simulation, data_file: str, pair: str = "hooke/history") -> list[str]:
    """Commands that read the data file and set up the same model (no run)."""
    a = math.radians(sim.alpha)
    return [
        "dimension 2",
        "units lj",
        "atom_style sphere",
        "atom_modify map array",
        "boundary p fm p",
        "comm_modify vel yes",
        f"read_data {data_file}",
        f"group mobile type {TYPE_MOBILE}",
        f"group substrate type {TYPE_FIXED}",
        "# read_data sets sphere masses 4/3 pi r^3 rho even in 2d: make them discs, m = rho pi r^2",
        "variable rho_area atom mass/(4.0/3.0*PI*radius^3)",
        "set group all density/disc v_rho_area",
        *pair_commands(sim, pair),
        f"neighbor {_g(sim.skin)} bin",
        "neigh_modify delay 0 every 1 check yes exclude group substrate substrate",
        f"timestep {_g(sim.dt)}",
        "fix integrate mobile nve/sphere disc",
        "fix base substrate freeze",
        f"fix weight mobile gravity 1.0 vector {_g(math.sin(a))} {_g(-math.cos(a))} 0.0",
        "fix plane all enforce2d",
    ]


def lammps_script(sim: Simulation, data_file: str = DATA_NAME, pair: str = "hooke/history",
                  nsteps: int = 100000) -> str:
    m = sim.model
    me_lo, me_hi = _pair_meff_range(sim)
    head = [
        "# LAMMPS input written by incline (incline.dem.export): continue an incline DEM state",
        "# with the same contact model. Reduced units: <d> = <m> = g = 1 (units lj).",
        f"# kn = {_g(m.kn)}  kt = {_g(m.kt)}  mu = {_g(m.mu)}  restitution = {_g(m.restitution)}  "
        f"zeta = {m.zeta:.6g}  t_c = {m.t_c:.6g}  dt = {_g(sim.dt)}  alpha = {_g(sim.alpha)} deg",
        "# Tangential springs start at zero (LAMMPS reads no contact history from a data file).",
    ]
    if m.rolling_friction > 0:
        head.append(f"# rolling resistance mu_r = {_g(m.rolling_friction)}, kr = {_g(m.kr)}: rolling "
                    "springs start at zero too.")
    if pair == "hooke/history":
        zlo = m.zeta * math.sqrt(me_lo / M_EFF_REF)
        zhi = m.zeta * math.sqrt(me_hi / M_EFF_REF)
        e_lo = clamped_collision(min(zhi, 0.999999))[0]
        e_hi = clamped_collision(min(zlo, 0.999999))[0]
        head += [
            "# gran/hooke/history damps with -m_eff gamma_n v_n (gamma_n per unit mass, one value",
            "# for all pairs); incline with -2 zeta sqrt(kn m_eff) v_n. gamma_n below matches the",
            f"# pair of two mean grains (m_eff = {M_EFF_REF}); this layer's contacts (m_eff in "
            f"[{me_lo:.4g}, {me_hi:.4g}])",
            f"# get restitutions in [{e_lo:.4g}, {e_hi:.4g}] instead of {_g(m.restitution)}. "
            "Use the 'granular' export for exact damping.",
        ]
    else:
        head += ["# pair_style granular, damping tsuji: -alpha(e*) sqrt(m_eff kn) v_n with alpha(e*) = "
                 f"2 zeta = {2 * m.zeta:.6g}: the same damping as incline for every pair."]
    body = lammps_setup(sim, data_file, pair)
    tail = [
        f"variable nsteps index {int(nsteps)}",
        "compute ke mobile ke",
        "compute rke mobile erotate/sphere",
        "variable ke_grain equal (c_ke+c_rke)/count(mobile)",
        "thermo_style custom step time v_ke_grain",
        "thermo 1000",
        "dump traj all custom 10000 traj.lammpstrj id type radius mass x y vx vy omegaz",
        "run ${nsteps}",
        "write_data final.data",
    ]
    return "\n".join(head + [""] + body + [""] + tail) + "\n"


def write_lammps(obj, directory, pair: str = "hooke/history", nsteps: int = 100000) -> dict:
    """Write ``layer.data`` and ``in.incline`` into ``directory``; returns their paths.

    ``obj``: a Simulation, a Layer or state dataset, or a netCDF path. Run with
    ``cd DIR && lmp -in in.incline [-var nsteps N]``.
    """
    if pair not in PAIR_STYLES:
        raise ValueError(f"LAMMPS pair style {pair!r} unknown; allowed: {PAIR_STYLES}")
    if int(nsteps) < 0:
        raise ValueError(f"nsteps = {nsteps} must be >= 0")
    sim = as_simulation(obj)
    d = Path(directory)
    if d.exists() and not d.is_dir():
        raise ValueError(f"{d} exists and is not a directory")
    d.mkdir(parents=True, exist_ok=True)
    data = d / DATA_NAME
    script = d / SCRIPT_NAME
    data.write_text(lammps_data(sim))
    script.write_text(lammps_script(sim, DATA_NAME, pair, nsteps))
    return {"data": data, "script": script}


def lammps_class():
    """The ``lammps.lammps`` class, loading MPICH's libmpi first when needed.

    The PyPI wheel's liblammps needs libmpi.so.12, which the ``mpich`` wheel puts in the
    environment's ``lib/``; that folder is not on the loader's path inside a virtual
    environment (only the ``lmp`` wrapper sets LD_LIBRARY_PATH), so we load it by path
    with RTLD_GLOBAL before importing ``lammps``. Raises ImportError when unavailable.
    """
    try:
        from importlib import metadata
        libs = [f for f in metadata.files("mpich") or [] if str(f).endswith("libmpi.so.12")]
        if libs:
            ctypes.CDLL(str(libs[0].locate()), mode=ctypes.RTLD_GLOBAL)
    except (metadata.PackageNotFoundError, OSError):
        pass
    try:
        from lammps import lammps
    except OSError as exc:  # the module imports but its library does not load
        raise ImportError(f"lammps library not loadable: {exc}") from exc
    return lammps


def open_lammps(quiet: bool = True):
    """A LAMMPS instance (log and screen off when quiet). Raises ImportError when absent."""
    lammps = lammps_class()
    try:
        return lammps(cmdargs=["-log", "none", "-screen", "none"] if quiet else [])
    except OSError as exc:
        raise ImportError(f"lammps library not loadable: {exc}") from exc


# ---------------------------------------------------------------------------- OVITO
def xyz_text(sim: Simulation) -> str:
    """Extended XYZ frame of the state (OVITO reads it with its properties and cell)."""
    ylo, yhi = box_y(sim)
    species = np.where(sim.fixed == 1, "S", "G")
    hdr = (f'Lattice="{_g(sim.L)} 0.0 0.0 0.0 {_g(yhi - ylo)} 0.0 0.0 0.0 1.0" '
           f'Origin="0.0 {_g(ylo)} -0.5" '
           'Properties=species:S:1:pos:R:3:radius:R:1:mass:R:1:velo:R:3:omega_z:R:1:fixed:I:1 '
           f'pbc="T F F" Time={_g(sim.time)} step={sim.step} alpha={_g(sim.alpha)} '
           f'kn={_g(sim.model.kn)} kt={_g(sim.model.kt)} mu={_g(sim.model.mu)} dt={_g(sim.dt)}')
    lines = [str(sim.n), hdr]
    for k in range(sim.n):
        lines.append(f"{species[k]} {_g(sim.x[k])} {_g(sim.y[k])} 0.0 {_g(sim.radius[k])} "
                     f"{_g(sim.mass[k])} {_g(sim.vx[k])} {_g(sim.vy[k])} 0.0 {_g(sim.w[k])} "
                     f"{int(sim.fixed[k])}")
    return "\n".join(lines) + "\n"


def write_xyz(obj, path) -> Path:
    """Write the extended XYZ file of ``obj`` (see :func:`as_simulation`) to ``path``."""
    sim = as_simulation(obj)
    p = Path(path)
    if p.is_dir():
        raise ValueError(f"{p} is a directory; give the XYZ file's path")
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(xyz_text(sim))
    return p


def read_xyz(path) -> dict:
    """The per-grain columns of an extended XYZ file written by :func:`write_xyz`."""
    lines = Path(path).read_text().splitlines()
    n = int(lines[0])
    rows = [ln.split() for ln in lines[2:2 + n]]
    col = lambda k: np.array([float(r[k]) for r in rows])
    return dict(species=[r[0] for r in rows], x=col(1), y=col(2), radius=col(4), mass=col(5),
                vx=col(6), vy=col(7), w=col(9), fixed=col(10).astype(int), header=lines[1])
