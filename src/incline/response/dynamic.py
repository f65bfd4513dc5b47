"""Overload response by dynamic relaxation (the paper's method), on the DEM engine.

The static layer is first relaxed once more, unloaded, to a tighter criterion: every
mobile grain's unbalanced force below ``RESPONSE_TOL min(1, |F0|) / N_mobile`` of its weight (and the
same for torques, KE below 1e-12), so that the residual forces of the whole layer add up
to at most ~RESPONSE_TOL <m> g: with the layer criterion alone (1e-4 per grain) a
3600-grain layer's residuals add up to ~0.1 <m> g, 10 % of F0, which the difference of
two states would count as response. For each load grain and angle theta, the DEM restarts
from that relaxed baseline (positions, springs), a constant force F0 (sin theta, -cos theta) in the simulation frame (that is
F0 (sin theta t_hat + cos theta n_hat)) is applied at the grain's centre, and the layer
is relaxed to the DEM's static criterion under the global relaxation damping
(``incline.dem.engine.GAMMA_RELAX``; it changes the path, not the equilibrium reached,
in this linear, reversible regime). The response is the state after minus before.

The force is applied at once by default, as in the paper. With ``ramp_time`` T > 0 it
grows instead in ``ramp_steps`` equal steps over T (damped as above), then the relaxation
follows: a quasi-static loading, with no dynamic overshoot. Measured
(``benchmarks/response_crosscheck.py``, worst load, % of the sigma_nn peak): on a 300-grain
RL layer T = 20 lowered the dynamic-linear gap at theta = -60 / 60 from 6.6 / 9.2 % to
2.8 / 6.7 % (T = 50 and 100 gave the same as 20); on a 900-grain RL layer it did not
(7.6-12.6 % at once, 8.7-14.2 % ramped), nor the DEM's own F0 vs F0/2 gap. The per-load
gap at F0 = 1 <m> g is the DEM's own nonlinearity (contacts near the load that slide),
not an overshoot: at F0 = 0.1 the same loads agree to 1.7-6.3 %, see docs/response.md.
The ramped relaxation is the quasi-static response that :mod:`.incremental` follows
(per load within 0.4 % in 90 % of 264 loads at N = 900); near alpha_c the load applied at
once differs from it (GG at 23 deg, N = 900: means 2.9-6.8 %), by the overshoot.

Diagnostics per (load, theta), against the relaxed baseline: ``n_opened`` (its contacts
no longer in contact after), ``n_closed`` (new contacts after), ``n_slid`` (contacts below
the Coulomb limit in the baseline that were at it, to ``SLIDE_TOL``, at some instant of the
relaxation: sampled every ``SLIP_SAMPLE`` steps and at the end; a contact that slides and
then unloads a little is counted, which a look at the final state alone would miss),
``steps`` (DEM steps of the relaxation), ``static`` (1 if the criterion was met within
``max_time``).
"""
from __future__ import annotations

import math

import numpy as np

from ..dem.engine import GAMMA_RELAX, StaticCriterion
from ..dem.state import simulation_from_layer

SLIDE_TOL = 1e-9
SLIP_SAMPLE = 250     # DEM steps between two looks for contacts at the Coulomb limit
RAMP_TIME = 0.0      # sqrt(<d>/g): default ramp of the load (0: applied at once, the paper's way)
RAMP_STEPS = 20      # equal force increments of the ramp
RESPONSE_TOL = 1e-3   # <m> g: the largest summed residual force tolerated in a response


def response_criterion(layer_ds, force_tol=None, F0=1.0):
    """The tight static criterion of the response relaxations (see the module docstring):
    per-grain force tolerance ``RESPONSE_TOL min(1, |F0|) / N_mobile`` (<m> g), so that the
    summed residuals stay below RESPONSE_TOL of the overload also for F0 < 1."""
    a = layer_ds.attrs
    n_mob = max(1, int(np.sum(layer_ds["fixed"].values == 0)))
    scale = min(1.0, abs(float(F0))) if F0 else 1.0
    tol = force_tol if force_tol is not None else min(a.get("prep_force_tol", 1e-4),
                                                     RESPONSE_TOL * scale / n_mob)
    return StaticCriterion(force_tol=tol, ke_tol=1e-12, hold_time=a.get("prep_hold_time", 1.0))


def relaxed_baseline(layer_ds, crit, max_time=200.0, gamma=GAMMA_RELAX):
    """The layer relaxed, unloaded, to ``crit``: the Simulation, and whether it got there."""
    sim = simulation_from_layer(layer_ds)
    outcome = sim.run_to_static(max_time, gamma=gamma, criterion=crit, label="baseline")
    return sim, outcome == "static"


def _pairs(i, j):
    lo, hi = np.minimum(i, j), np.maximum(i, j)
    return set(zip(lo.tolist(), hi.tolist()))


def respond_dynamic(layer_ds, load_grains, thetas, F0, max_time=200.0, gamma=GAMMA_RELAX,
                    force_tol=None, ramp_time=None, ramp_steps=RAMP_STEPS, **_ignored):
    """Relaxed states for every (load grain, theta); see the module docstring."""
    a = layer_ds.attrs
    ramp_time = RAMP_TIME if ramp_time is None else float(ramp_time)
    if not (ramp_time >= 0 and math.isfinite(ramp_time)):
        raise ValueError(f"ramp_time = {ramp_time!r} is outside the allowed range [0, inf) "
                         "(simulated time units)")
    if not (isinstance(ramp_steps, (int, np.integer)) and ramp_steps >= 1):
        raise ValueError(f"ramp_steps = {ramp_steps!r} is outside the allowed range: integers >= 1")
    crit = response_criterion(layer_ds, force_tol, F0)
    base_sim, base_ok = relaxed_baseline(layer_ds, crit, max_time, gamma)
    mu = a["mu"]
    c0 = base_sim.contacts()
    before = _pairs(c0["i"], c0["j"])
    at_limit0 = _at_limit(c0["i"], c0["j"], c0["fn"], c0["ft"], mu)
    results = []
    for g in load_grains:
        row = []
        for th in thetas:
            sim = _copy(base_sim)
            fx = np.zeros(sim.n)
            fy = np.zeros(sim.n)
            t = math.radians(th)
            fx[int(g)] = F0 * math.sin(t)
            fy[int(g)] = -F0 * math.cos(t)
            step0 = sim.step
            slid = set()

            def look(s, slid=slid):
                cc = s.contacts()
                slid |= _at_limit(cc["i"], cc["j"], cc["fn"], cc["ft"], mu)

            if ramp_time > 0 and F0 != 0:
                n_inc = max(1, int(round(ramp_time / ramp_steps / sim.dt)))
                for q in range(1, ramp_steps):
                    sim.set_external_force(fx * (q / ramp_steps), fy * (q / ramp_steps))
                    sim.run(n_inc, gamma=gamma)
                    look(sim)
            sim.set_external_force(fx, fy)

            outcome = sim.run_to_static(max_time, gamma=gamma, criterion=crit, label="respond",
                                        chunk=SLIP_SAMPLE, on_chunk=look)
            look(sim)
            c = sim.contacts()
            after = _pairs(c["i"], c["j"])
            slid -= at_limit0
            row.append({
                "x": sim.x.copy(), "y": sim.y.copy(),
                "contact_i": c["i"], "contact_j": c["j"], "nx": c["nx"], "ny": c["ny"],
                "fn": c["fn"], "ft": c["ft"],
                "diagnostics": {"n_opened": len(before - after), "n_closed": len(after - before),
                                "n_slid": len(slid), "steps": sim.step - step0,
                                "static": int(outcome == "static" and base_ok)},
            })
        results.append(row)
    return results


def _copy(sim):
    """An independent copy of a Simulation (same state, same springs)."""
    from ..dem.state import simulation_from_state, state_dataset
    return simulation_from_state(state_dataset(sim))


def _at_limit(i, j, fn, ft, mu):
    """Pairs (low, high index) whose contact is loaded at the Coulomb limit (to SLIDE_TOL)."""
    on = (fn > 0) & (np.abs(ft) >= (1 - SLIDE_TOL) * mu * fn)
    return _pairs(np.asarray(i)[on], np.asarray(j)[on])
