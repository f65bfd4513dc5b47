"""A flowing layer recognised early: the criterion and its watch over the own dynamics.

Today's answer for a layer that does not stop is ``flowing`` at ``max_time`` (1000 time
units): most of a flowing layer's cost. The criterion calls a layer flowing as soon as its
own dynamics (contact damping only, :func:`.settle.own_dynamics`) are clearly a steady or
accelerating flow. At a sample time t (every own-dynamics chunk, 2000 steps) it holds when,
over the window [t - flow_window, t], all inside one uninterrupted stretch of own dynamics:

* every sample's kinetic energy per mobile grain is >= ``flow_ke_min`` (<m> g <d>) and
  every sample's mean downhill velocity of the mobile grains is >= ``flow_vx_min``
  (sqrt(g <d>)): the layer moves as a whole, far above the quench switch ke_switch;
* no downward trend: the mean of the second half of the window is at least
  (1 - ``flow_trend_tol``) times the mean of the first half, for the kinetic energy and
  for the mean velocity alike (a decelerating flow, which may stop, is never called).

Modes (``flow_detect``): ``"off"`` (today's answer only), ``"shadow"`` (the time the
criterion would call the layer flowing is recorded, the run goes on to today's answer, and
the samples are kept as Layer variables ``flow_t``, ``flow_ke``, ``flow_vx``,
``flow_t0``, the start of the sample's stretch of own dynamics: one run validates the
criterion), ``"on"`` (the layer ends ``flowing``
when the criterion holds). In ``"shadow"`` and ``"on"`` the Layer's attributes say when it
was called (``info_flow_called_time``, simulated time since the protocol's start;
``info_flow_called_wall``, wall seconds since the protocol started, AV: since the tilt) and why
(``info_flow_called_ke``, ``info_flow_called_vx``: the window's smallest kinetic energy
per grain and mean velocity; ``info_flow_called_ke_trend``, ``info_flow_called_vx_trend``:
second-half over first-half means, minus one); NaN when never called. The validation,
against today's answer, is ``benchmarks/flowing_early.py`` (figures in docs/prepare.md).
Simulation frame and reduced units of docs/conventions.md.
"""
from __future__ import annotations

import math
import time as _time

import numpy as np

from ..io import attrs

FLOW_MODES = ("off", "shadow", "on")
CALLED_KEYS = ("time", "wall", "ke", "vx", "ke_trend", "vx_trend")


def steady_flow(t, ke, vx, t_start, window, ke_min, vx_min, trend_tol):
    """The criterion (module docstring) at the last sample of one stretch of own dynamics
    that began at t_start: None if it does not hold, else (smallest KE/grain, smallest mean
    vx, KE trend, vx trend) over the window. t, ke, vx: the stretch's samples, in time order."""
    t = np.asarray(t, float)
    if t.size < 4 or t[-1] - t_start < window:
        return None
    sel = t >= t[-1] - window
    tw, kw, vw = t[sel], np.asarray(ke, float)[sel], np.asarray(vx, float)[sel]
    if kw.min() < ke_min or vw.min() < vx_min:
        return None
    late = tw > tw[-1] - 0.5 * window
    if late.all() or not late.any():
        return None
    ke_tr = kw[late].mean() / kw[~late].mean() - 1.0
    vx_tr = vw[late].mean() / vw[~late].mean() - 1.0
    if ke_tr < -trend_tol or vx_tr < -trend_tol:
        return None
    return float(kw.min()), float(vw.min()), float(ke_tr), float(vx_tr)


class FlowWatch:
    """The criterion applied, sample after sample, to a layer's own dynamics (see the
    module docstring). ``start_stretch`` begins a stretch of own dynamics (the samples of
    an earlier one never count), ``sample`` adds one and tells whether the run must end
    ``flowing`` now (mode "on" and called), ``stop`` says whether it has been called in
    mode "on"; ``record`` writes the outcome into the protocol's info and Layer variables."""

    def __init__(self, cfg, t0: float = 0.0):
        self.mode = cfg.flow_detect
        self.par = (cfg.flow_window, cfg.flow_ke_min, cfg.flow_vx_min, cfg.flow_trend_tol)
        self.t0 = t0                         # the protocol's start (AV: the tilt)
        self.wall0 = _time.perf_counter()
        self.t, self.ke, self.vx, self.t0s = [], [], [], []
        self.k = -1                          # current stretch
        self.t_start = math.nan
        self.first = 0                       # index of the current stretch's first sample
        self.called = None

    @property
    def stop(self) -> bool:
        return self.mode == "on" and self.called is not None

    def start_stretch(self, time: float):
        self.k += 1
        self.t_start = time
        self.first = len(self.t)

    def sample(self, sim) -> bool:
        if self.mode == "off":
            return False
        mob = sim.fixed == 0
        nmob = max(1, int(mob.sum()))
        self.t.append(sim.time - self.t0)
        self.ke.append(sim.kinetic_energy() / nmob)
        self.vx.append(float(np.mean(sim.vx[mob])) if mob.any() else 0.0)
        self.t0s.append(self.t_start - self.t0)
        if self.called is None:
            got = steady_flow(self.t[self.first:], self.ke[self.first:], self.vx[self.first:],
                              self.t_start - self.t0, *self.par)
            if got is not None:
                self.called = (self.t[-1], _time.perf_counter() - self.wall0) + got
        return self.stop

    def record(self, info: dict, layer_vars: dict):
        if self.mode == "off":
            return
        got = self.called or (math.nan,) * len(CALLED_KEYS)
        info.update({f"flow_called_{k}": v for k, v in zip(CALLED_KEYS, got)})
        if self.mode == "shadow":
            for name, vals, unit, what in (
                    ("flow_t", self.t, "time", "own-dynamics sample time since the protocol's start"),
                    ("flow_ke", self.ke, "energy", "kinetic energy per mobile grain"),
                    ("flow_vx", self.vx, "velocity", "mean downhill velocity of the mobile grains"),
                    ("flow_t0", self.t0s, "time", "start of the sample's stretch of own dynamics")):
                layer_vars[name] = ("flow_sample", np.asarray(vals), attrs(unit, what))

    # checkpoints: the watch's state as plain arrays and numbers
    def state(self):
        arrays = {"flow_t": np.asarray(self.t, float), "flow_ke": np.asarray(self.ke, float),
                  "flow_vx": np.asarray(self.vx, float),
                  "flow_t0": np.asarray(self.t0s, float)}
        info = {"flow_k": self.k, "flow_t_start": self.t_start, "flow_first": self.first,
                "flow_called": list(self.called) if self.called else None}
        return arrays, info

    def restore(self, arrays, info):
        if "flow_t" not in arrays:
            return
        self.t = [float(v) for v in np.atleast_1d(arrays["flow_t"])]
        self.ke = [float(v) for v in np.atleast_1d(arrays["flow_ke"])]
        self.vx = [float(v) for v in np.atleast_1d(arrays["flow_vx"])]
        self.t0s = [float(v) for v in np.atleast_1d(arrays["flow_t0"])]
        self.k, self.t_start, self.first = info["flow_k"], info["flow_t_start"], info["flow_first"]
        self.called = tuple(info["flow_called"]) if info["flow_called"] else None
