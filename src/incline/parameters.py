"""Every user-facing parameter of ``incline`` in one typed table: type, default, allowed
range and help. The command-line options are made from it (:func:`add_option`),
:class:`incline.prepare.settings.PrepareConfig` checks its fields with it, and
tests/test_inputs_parameters.py checks that the workflow schema
(workflow/schemas/config.schema.yaml) and the dataclass defaults agree with it.

Ranges are written so that NaN fails them: a value passes only if ``lo <= v`` (or
``lo < v``) and ``v <= hi`` (or ``v < hi``) are *true*; every float must be finite and every
integer must fit an int64 (the attributes that record them).
Units: reduced (<d> = <m> = g = 1, docs/conventions.md), angles in degrees.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
from typing import Any

import numpy as np

from . import config as C
from .errors import InputError

SEED_MAX = 2 ** 63   # integers (seeds, counts) are stored as int64 attributes


@dataclasses.dataclass(frozen=True)
class Param:
    """One parameter: ``type`` (float, int or str), ``default``, range ``lo``/``hi``
    (None: unbounded; ``lo_open``/``hi_open``: the bound itself excluded) or ``choices``,
    ``nonzero`` (0 refused), and ``help`` (what it is, with its units)."""
    name: str
    type: type
    default: Any
    help: str
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple | None = None
    nonzero: bool = False
    even: bool = False

    @staticmethod
    def _fmt(v) -> str:
        return "2**63" if v == SEED_MAX else (str(v) if isinstance(v, int) else f"{v:g}")

    def range_text(self) -> str:
        """The allowed values, as the error messages and --help say them."""
        if self.choices is not None:
            return "one of " + ", ".join(map(str, self.choices))
        if self.type is str:
            return "a string"
        kind = "an integer" if self.type is int else "a finite number"
        if self.lo is not None and self.hi is not None:
            txt = (f"{'(' if self.lo_open else '['}{self._fmt(self.lo)}, {self._fmt(self.hi)}"
                   f"{')' if self.hi_open else ']'}")
        elif self.lo is not None:
            txt = f"{'>' if self.lo_open else '>='} {self._fmt(self.lo)}"
        elif self.hi is not None:
            txt = f"{'<' if self.hi_open else '<='} {self._fmt(self.hi)}"
        else:
            txt = ""
        extra = (", nonzero" if self.nonzero else "") + (", even" if self.even else "")
        if self.type is int and self.hi is None:
            extra += ", below 2**63"
        return f"{kind}{' in ' + txt if txt.startswith(('(', '[')) else (' ' + txt if txt else '')}{extra}"

    def ok(self, v) -> bool:
        """True where ``v`` is an allowed value (NaN never is)."""
        if self.choices is not None:
            return v in self.choices
        if self.type is int:
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
                return False
            if not -SEED_MAX <= v < SEED_MAX:    # every integer is stored as an int64
                return False
        elif self.type is float:
            if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
                return False
            if not math.isfinite(v):
                return False
        elif not isinstance(v, self.type):
            return False
        good = True
        if self.lo is not None:
            good = good and bool(self.lo < v if self.lo_open else self.lo <= v)
        if self.hi is not None:
            good = good and bool(v < self.hi if self.hi_open else v <= self.hi)
        if self.nonzero:
            good = good and v != 0
        if self.even:
            good = good and v % 2 == 0
        return good

    def check(self, value, where: str | None = None):
        """``value`` if allowed, else InputError naming the parameter and its range."""
        if not self.ok(value):
            hint = ""
            if isinstance(value, bool) and self.choices and {"on", "off"} & set(self.choices):
                hint = (" (YAML reads an unquoted on/off/yes/no as a boolean: write it quoted, "
                        f"'{'on' if value else 'off'}')")
            raise InputError(f"{where or self.name} = {value!r} is outside the allowed range: "
                             f"{self.range_text()}{hint}")
        return value

    def parse(self, text: str):
        """The command-line string ``text`` as a checked value (for argparse's ``type``)."""
        try:
            v = self.type(text)
        except (TypeError, ValueError):
            raise argparse.ArgumentTypeError(f"{text!r} is not {self.range_text()}") from None
        if not self.ok(v):
            raise argparse.ArgumentTypeError(f"{text!r} is outside the allowed range: "
                                             f"{self.range_text()}")
        return v


def _p(name, type_, default, help_, **kw):
    return Param(name, type_, default, help_, **kw)


_POS = dict(lo=0.0, lo_open=True)   # > 0
_NONNEG = dict(lo=0.0)              # >= 0

_TABLE = [
    # --- a layer (incline prepare; PrepareConfig)
    _p("prep", str, "RL", "preparation protocol: GG grain by grain, RL rain-like, AV avalanched",
       choices=("GG", "RL", "AV")),
    _p("alpha", float, 0.0, "substrate tilt, degrees", lo=0.0, hi=45.0, hi_open=True),
    _p("n_grains", int, 3600, "number of mobile grains N of a layer", lo=20),
    _p("seed", int, 0, "random seed", lo=0, hi=SEED_MAX, hi_open=True),
    _p("aspect", float, 1.0 / 6.0, "aspect ratio h/L that sizes the periodic box",
       lo=0.0, hi=10.0, lo_open=True),
    _p("phi_guess", float, 0.82, "packing fraction guessed to size the box", lo=0.3, hi=0.9),
    _p("size_dist", str, "uniform", "grain diameter distribution", choices=("uniform", "bidisperse")),
    _p("d_min", float, C.DEFAULT_D_MIN, "smallest diameter, <d> ((d_min + d_max)/2 = 1)",
       lo=0.0, hi=1.0, lo_open=True),
    _p("d_max", float, C.DEFAULT_D_MAX, "largest diameter, <d> ((d_min + d_max)/2 = 1)",
       lo=1.0, hi=2.0, hi_open=True),
    _p("kn", float, C.DEFAULT_KN, "normal contact stiffness, <m> g / <d>", **_POS),
    _p("kt_over_kn", float, C.DEFAULT_KT_OVER_KN, "tangential over normal stiffness", lo=0.0, hi=10.0),
    _p("mu", float, C.DEFAULT_MU, "Coulomb friction coefficient of the contacts", lo=0.0, hi=10.0),
    _p("restitution", float, C.DEFAULT_RESTITUTION, "normal restitution coefficient",
       lo=0.0, hi=1.0, lo_open=True),
    _p("dt_over_tc", float, C.DEFAULT_DT_OVER_TC, "time step over the binary contact duration",
       lo=0.0, hi=0.2, lo_open=True),
    # rolling resistance (issue 19 item 5): off at 0; see docs/dem.md "Rolling resistance"
    _p("rolling_friction", float, 0.0, "rolling friction mu_r: rolling moment limited by "
       "mu_r R_eff f_n (0: none)", lo=0.0, hi=1.0),
    _p("force_tol", float, C.STATIC_FORCE_TOL, "static criterion: unbalanced force / weight", **_POS),
    _p("ke_tol", float, C.STATIC_KE_TOL, "static criterion: kinetic energy per grain, <m> g <d>", **_POS),
    _p("hold_time", float, C.STATIC_HOLD_TIME, "static criterion: time held, sqrt(<d>/g)", **_POS),
    _p("gamma_relax", float, 2.0, "global damping rate of the relaxation, sqrt(g/<d>)", **_POS),
    _p("ke_switch", float, 1e-4, "kinetic energy per grain that switches to the relaxation", **_POS),
    _p("max_time", float, 1000.0, "time limit of a preparation, sqrt(<d>/g)", **_POS),
    _p("rl_pitch", float, 1.25, "RL: lattice pitch of the rain, <d> (> d_max)", **_POS),
    _p("rl_y0", float, 1.5, "RL: height of the rain's lowest row above the substrate, <d>", **_NONNEG),
    _p("rl_slices", int, 1, "RL and AV's start: the rain in this many successive slices of rows, "
       "each added rl_y0 above the deposit (1: the paper's single rain)", lo=1),
    _p("rl_slice_time", float, 20.0, "RL: time each slice of the rain falls before the next is "
       "added, sqrt(<d>/g)", **_POS),
    _p("av_flow_alpha", float, 20.0, "AV: tilt of the flow, degrees", lo=0.0, hi=60.0,
       lo_open=True, hi_open=True),
    _p("av_steady_window", float, 20.0, "AV: window of the steady-flow test, sqrt(<d>/g)", **_POS),
    _p("av_steady_tol", float, 0.05, "AV: relative change allowed in the window", **_POS),
    _p("av_flow_lengths", float, 3.0, "AV: flow travel in system lengths", **_POS),
    _p("av_min_flow_time", float, 20.0, "AV: least flow time, sqrt(<d>/g)", **_POS),
    _p("av_max_flow_time", float, 2000.0, "AV: longest flow time, sqrt(<d>/g)", **_POS),
    _p("av_quench_time", float, 10.0, "AV: damped quench time, sqrt(<d>/g)", **_POS),
    _p("release_time", float, 20.0, "time of the release check, sqrt(<d>/g)", **_POS),
    _p("gg_gap", float, 0.01, "GG: gap of a dropped grain above the pile, <d>", **_POS),
    _p("gg_active_radius", float, 4.0, "GG: radius of the relaxed region, <d>", **_POS),
    _p("gg_shell", float, 2.5, "GG: shell of fixed grains around it, <d>", **_POS),
    _p("gg_force_tol", float, 1e-2, "GG: unbalanced force / weight that settles a drop", **_POS),
    _p("gg_gamma", float, 2.0, "GG: damping rate between drops, sqrt(g/<d>)", **_POS),
    _p("gg_hold_time", float, 0.2, "GG: time a drop's criterion is held, sqrt(<d>/g)", **_POS),
    _p("gg_max_drop_time", float, 50.0, "GG: longest relaxation of one drop, sqrt(<d>/g) "
       "(> gg_hold_time)", **_POS),
    _p("gg_scheme", str, "local", "GG: relax a local region per drop, or the full layer",
       choices=("local", "full")),
    _p("gg_global_rows", float, 0.25, "GG: whole-layer relaxation every this many rows (0: none)",
       **_NONNEG),
    _p("gg_checkpoint_every", int, 200, "GG: drops between checkpoints", lo=1),
    _p("gg_dt_over_tc", float, 0.0, "GG: time step of the drops and whole-deposit relaxations "
       "over the binary contact duration (0: dt_over_tc; the final settle always runs at "
       "dt_over_tc)", lo=0.0, hi=0.2),
    # --- how a layer is arrested: GG between drops, AV after the tilt (issue 19, docs/prepare.md)
    _p("gg_dynamics", str, "damped", "GG: between drops, damped (gg_gamma from the start) or own "
       "(contact damping only until KE/grain < ke_switch, then gg_gamma)", choices=("damped", "own")),
    _p("av_arrest", str, "damp_release", "AV: arrest after the tilt: damp_release (av_quench_gamma "
       "for av_quench_time, then own dynamics); zero_velocities (velocities and spins set to 0, "
       "then own dynamics); until_static (damped to the static criterion, then the release check)",
       choices=("damp_release", "zero_velocities", "until_static")),
    _p("av_quench_gamma", float, 0.0, "AV: damping rate of the arrest, sqrt(g/<d>) (0: gamma_relax)",
       **_NONNEG),
    # --- the roughness of the base (prepare/box.py, dem/grains.py substrate)
    _p("base_spacing", float, 1.0, "spacing of the fixed base discs' centres, <d> (rounded "
       "to divide the period)", lo=0.0, hi=10.0, lo_open=True),
    _p("base_d_scale", float, 1.0, "diameters of the fixed base discs over the grains' "
       "(drawn from the same distribution)", lo=0.0, hi=10.0, lo_open=True),
    # --- the alpha_c study (incline alpha-c-study)
    _p("phi_angles", int, 2, "phi of a scan: its static layers at this many lowest angles", lo=1),
    _p("study_reference", str, None, "the variant the others are compared with (the "
       "figure's sensitivity panels)"),
    _p("study_resolution", float, None, "the --scan groups' resolution, degrees (recorded)",
       **_POS),
    # --- the response (incline respond, respond-batch)
    _p("theta", float, 0.0, "overload angle from +n, degrees", lo=-90.0, hi=90.0),
    _p("loads", int, 12, "number of load points per layer", lo=1),
    _p("load_depth", float, 1.5, "depth of a load grain's top below the local surface, <d>",
       **_NONNEG),
    _p("surface_tol", float, None, "top-layer rule: top within this of its bin's highest, <d>",
       **_POS),
    _p("method", str, "linear", "response method", choices=("linear", "incremental", "dynamic")),
    _p("w", float, C.COARSE_GRAINING_W, "coarse-graining length w, <d>", **_POS),
    _p("F0", float, C.F0, "overload force F0, <m> g", nonzero=True),
    _p("strip", float, 1.0, "thickness of the bottom strip, <d>", **_NONNEG),
    _p("slip_iterations", int, 0, "linear method: Coulomb re-solves per load and angle", lo=0),
    _p("baseline", str, "relaxed", "dynamic method: the baseline subtracted",
       choices=("static", "relaxed")),
    _p("ramp_time", float, None, "dynamic method: ramp of the load, sqrt(<d>/g)", **_NONNEG),
    _p("batch", int, 0, "batch index", lo=0),
    _p("batch_size", int, None, "load points per batch", lo=1),
    # --- the microscopic analysis (incline micro)
    _p("bands", float, 3.0, "bulk bands above the substrate and below the surface, <d>", **_NONNEG),
    _p("epsilon", float, C.QUASI_SLIDING_EPS, "quasi-sliding threshold: mobilisation >= 1 - epsilon",
       lo=0.0, hi=1.0, lo_open=True, hi_open=True),
    _p("profile_bins", int, 20, "depth bins on n/h", lo=1),
    _p("mobilisation_bins", int, 20, "bins of the mobilisation PDF", lo=1),
    _p("psi_bins", int, 36, "bins of P(psi) on [0, 180)", lo=1),
    _p("order", int, 4, "highest (even) multiple of psi in the Fourier fit", lo=2, even=True),
    _p("own_weight_tol", float, 0.01, "own-weight grains: load along gravity / weight", **_NONNEG),
    # --- early recognition of a flowing layer (prepare/flowing.py)
    _p("flow_detect", str, "shadow", "flowing-layer detection: off; shadow (record when the "
       "criterion would call the layer flowing, run on); on (end the run at that call)",
       choices=("off", "shadow", "on")),
    _p("flow_window", float, 50.0, "time the flow criterion must hold, sqrt(<d>/g)", **_POS),
    _p("flow_ke_min", float, 1.0, "flow criterion: kinetic energy per grain, <m> g <d>", **_POS),
    _p("flow_vx_min", float, 0.1, "flow criterion: mean downhill velocity, sqrt(g <d>)", **_POS),
    _p("flow_trend_tol", float, 0.05, "flow criterion: allowed fall of the second half's means "
       "against the first half's", lo=0.0, hi=1.0, hi_open=True),
    # --- the fit, the figures, the export
    _p("map_size", int, 41, "points per axis of the Delta(R, T) map", lo=3),
    _p("n_boot", int, 100, "bootstrap resamples (over layers, see --boot-levels) for the "
       "standard errors (0: none, errors NaN)", lo=0),
    _p("boot_seed", int, 0, "seed of the bootstrap resamples", lo=0, hi=SEED_MAX, hi_open=True),
    _p("dpi", int, 150, "PNG resolution", lo=50, hi=600),
    _p("steps", int, 100000, "steps the LAMMPS script runs", lo=0),
]

PARAMETERS: dict[str, Param] = {p.name: p for p in _TABLE}


def check(name: str, value, where: str | None = None):
    """``PARAMETERS[name].check(value, where)``."""
    return PARAMETERS[name].check(value, where)


def add_option(parser, name: str, *flags, help: str | None = None, default=dataclasses.MISSING,
               **kw):
    """Add the option of parameter ``name`` to ``parser``: flag ``--name-with-dashes``
    unless ``flags`` are given, its type and range checked at parse time (one error line
    naming the option and the allowed range), its default and help from the table
    (``default`` and ``help`` override them for one command)."""
    p = PARAMETERS[name]
    flags = flags or ("--" + name.replace("_", "-"),)
    d = p.default if default is dataclasses.MISSING else default
    text = help or p.help
    if p.choices is not None:
        kw.setdefault("choices", p.choices)
    else:
        kw.setdefault("type", p.parse)
        text += f"; {p.range_text()}"
    if not kw.get("required"):
        kw["default"] = d
        text += "; default %(default)s"
    return parser.add_argument(*flags, dest=kw.pop("dest", name), help=text, **kw)
