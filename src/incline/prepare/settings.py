"""The settings of a preparation (:class:`PrepareConfig`) and their validation.

Box: period L = sqrt(N a / (phi_guess * aspect)), rounded to 0.01 <d>, with a = pi/4 <d^2>
the mean grain area and aspect = h/L; phi_guess only sizes the box, h and phi are measured.
Lengths in <d>, times in sqrt(<d>/g), energies in <m> g <d>, angles in degrees. What each
field does is said where it is used: settle.py (ke_switch, gamma_relax, release_time,
max_time), rain.py (rl_*), avalanche.py (av_*), grain_by_grain.py (gg_*), flowing.py
(flow_*: a flowing layer recognised early).
"""
from __future__ import annotations

import dataclasses
import math

from .. import config as C
from .flowing import FLOW_MODES
from ..dem import grains as G
from ..dem.engine import GAMMA_RELAX, StaticCriterion
from ..dem.params import ContactModel
from ..errors import InputError
from ..parameters import PARAMETERS

PREPS = ("GG", "RL", "AV")
MIN_THICKNESS = 4.0   # <d>: thinner layers are refused


@dataclasses.dataclass
class PrepareConfig:
    prep: str = "RL"
    alpha: float = 0.0
    n_grains: int = 3600
    seed: int = 0
    aspect: float = 1.0 / 6.0
    phi_guess: float = 0.82
    size_dist: str = "uniform"
    d_min: float = C.DEFAULT_D_MIN
    d_max: float = C.DEFAULT_D_MAX
    kn: float = C.DEFAULT_KN
    kt_over_kn: float = C.DEFAULT_KT_OVER_KN
    mu: float = C.DEFAULT_MU
    restitution: float = C.DEFAULT_RESTITUTION
    dt_over_tc: float = C.DEFAULT_DT_OVER_TC
    rolling_friction: float = 0.0
    force_tol: float = C.STATIC_FORCE_TOL
    ke_tol: float = C.STATIC_KE_TOL
    hold_time: float = C.STATIC_HOLD_TIME
    gamma_relax: float = GAMMA_RELAX
    ke_switch: float = 1e-4
    max_time: float = 1000.0
    rl_pitch: float = 1.25
    rl_y0: float = 1.5
    rl_slices: int = 1
    rl_slice_time: float = 20.0
    av_flow_alpha: float = 20.0
    av_steady_window: float = 20.0
    av_steady_tol: float = 0.05
    av_flow_lengths: float = 3.0
    av_min_flow_time: float = 20.0
    av_max_flow_time: float = 2000.0
    av_quench_time: float = 10.0
    av_arrest: str = "damp_release"
    av_quench_gamma: float = 0.0
    release_time: float = 20.0
    gg_gap: float = 0.01
    gg_active_radius: float = 4.0
    gg_shell: float = 2.5
    gg_force_tol: float = 1e-2
    gg_gamma: float = 2.0
    gg_hold_time: float = 0.2
    gg_max_drop_time: float = 50.0
    gg_scheme: str = "local"
    gg_global_rows: float = 0.25
    gg_checkpoint_every: int = 200
    gg_dynamics: str = "damped"
    gg_dt_over_tc: float = 0.0
    flow_detect: str = "shadow"
    flow_window: float = 50.0
    flow_ke_min: float = 1.0
    flow_vx_min: float = 0.1
    flow_trend_tol: float = 0.05
    base_spacing: float = 1.0
    base_d_scale: float = 1.0

    def validate(self):
        """One clear error naming the field and its allowed range, before any simulation:
        each field's range from :data:`incline.parameters.PARAMETERS`, then the checks that
        join fields."""
        def bad(field, val, rng):
            raise InputError(f"prepare: {field} = {val!r} is outside the allowed range {rng}")
        for f in dataclasses.fields(self):
            PARAMETERS[f.name].check(getattr(self, f.name), f"prepare: {f.name}")
        # the least a layer needs: (AV: damped quench + release before the switch) + check
        need = self.release_time * (2 if self.prep == "AV" else 1) + (
            self.av_quench_time if self.prep == "AV" and self.av_arrest == "damp_release" else 0.0)
        if need >= self.max_time:
            bad("max_time", self.max_time,
                f"> {need:g} (the release check{', the AV quench and release' if self.prep == 'AV' else ''}"
                " must fit in it)")
        if self.rl_pitch <= self.d_max:
            bad("rl_pitch", self.rl_pitch, f"> d_max = {self.d_max} (grains must not touch)")
        if self.prep == "GG" and self.gg_scheme == "local" and self.gg_shell <= self.d_max:
            bad("gg_shell", self.gg_shell, f"> d_max = {self.d_max} (a grain left out of a GG drop "
                "region must not touch the region's moving grains)")
        if self.av_max_flow_time < self.av_min_flow_time:
            bad("av_max_flow_time", self.av_max_flow_time,
                f">= av_min_flow_time = {self.av_min_flow_time}")
        if self.gg_max_drop_time <= self.gg_hold_time:
            bad("gg_max_drop_time", self.gg_max_drop_time,
                f"> gg_hold_time = {self.gg_hold_time} (a drop must be able to settle)")
        G.check_distribution(self.size_dist, self.d_min, self.d_max)
        spacing = self.period() / max(3, int(round(self.period() / self.base_spacing)))
        if spacing - self.base_d_scale * self.d_min >= self.d_min:  # the widest base gap
            bad("base_spacing", self.base_spacing,
                f"a spacing (here {spacing:.4g} <d>) below (1 + base_d_scale) d_min = "
                f"{(1 + self.base_d_scale) * self.d_min:g}: a grain of d_min must not fit "
                "between two base discs")
        self.model()  # validates the contact inputs
        StaticCriterion(self.force_tol, self.ke_tol, self.hold_time)
        h_est = self.aspect * self.period()
        if h_est < MIN_THICKNESS:
            raise InputError(
                f"prepare: n_grains = {self.n_grains} with aspect = {self.aspect:.3g} gives a layer "
                f"about {h_est:.2f} <d> thick; it must be at least {MIN_THICKNESS} <d> "
                f"(n_grains >= {math.ceil(self.min_grains())} at this aspect)")

    def model(self) -> ContactModel:
        """The contact model of these settings."""
        return ContactModel(kn=self.kn, kt_over_kn=self.kt_over_kn, mu=self.mu,
                            restitution=self.restitution, dt_over_tc=self.dt_over_tc,
                            rolling_friction=self.rolling_friction)

    def drop_model(self) -> ContactModel:
        """The contact model of GG's drops and whole-deposit relaxations: :meth:`model` with
        the time step gg_dt_over_tc t_c where gg_dt_over_tc > 0 (0: dt_over_tc, the same as
        the rest of the layer). The final settle and the release check always run at
        dt_over_tc."""
        if self.gg_dt_over_tc <= 0.0:
            return self.model()
        return dataclasses.replace(self.model(), dt_over_tc=self.gg_dt_over_tc)

    def grain_area(self) -> float:
        """Mean grain area pi/4 <d^2> of the size distribution, in <d>^2."""
        return math.pi / 4.0 * G.second_moment(self.size_dist, self.d_min, self.d_max)

    def period(self) -> float:
        """The box period L (module docstring), in <d>."""
        return round(math.sqrt(self.n_grains * self.grain_area() / (self.phi_guess * self.aspect)), 2)

    def min_grains(self) -> float:
        """The least n_grains whose estimated thickness aspect * L reaches MIN_THICKNESS."""
        # h_est = aspect * L >= MIN  <=>  N >= MIN^2 phi / (aspect a)
        return MIN_THICKNESS ** 2 * self.phi_guess / (self.aspect * self.grain_area())

    def criterion(self) -> StaticCriterion:
        """The static criterion a finished layer must meet."""
        return StaticCriterion(self.force_tol, self.ke_tol, self.hold_time)
