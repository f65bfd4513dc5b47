"""Overload response by dynamic relaxation (the paper's method), on the DEM engine; the
method ``"dynamic"`` (:class:`DynamicSolver`).

The static layer is first relaxed once more, unloaded, to a tighter criterion
(:func:`response_criterion`): every mobile grain's unbalanced force below
``RESPONSE_TOL min(1, |F0|) / N_mobile`` of its weight (and the same for torques, KE below
1e-12), so that the residual forces of the whole layer add up to at most ~RESPONSE_TOL
<m> g, which the difference of two states would otherwise count as response (with the
layer criterion alone they add up to of order N times its per-grain tolerance). For each
load grain and angle theta, the DEM restarts from that relaxed baseline (positions,
springs), a constant force F0 (sin theta, -cos theta) in the simulation frame (that is
F0 (sin theta t_hat + cos theta n_hat)) is applied at the grain's centre, and the layer
is relaxed to the DEM's static criterion under the global relaxation damping
(``incline.dem.engine.GAMMA_RELAX``; it changes the path, not the equilibrium reached,
in the linear, reversible regime).

The force is applied at once by default, as in the paper. With ``ramp_time`` T > 0 it
grows instead in ``ramp_steps`` equal steps over T (damped as above), then the relaxation
follows: a quasi-static loading, with no dynamic overshoot, the response that
:mod:`.incremental` follows. docs/response.md compares the two loadings with the linear
and incremental methods.

Diagnostics per (load, theta), against the relaxed baseline: ``n_opened`` (its contacts
no longer in contact after), ``n_closed`` (new contacts after), ``n_slid`` (contacts below
the Coulomb limit in the baseline that were at it, :func:`incline.contact_law.on_cone` to
``RELAXATION_SLIDING_TOL``, at some instant of the relaxation: sampled every
``SLIP_SAMPLE`` steps and at the end; a contact that slides and then unloads a little is
counted, which a look at the final state alone would miss), ``steps`` (DEM steps of the
relaxation), ``static`` (1 if the criterion was met within ``max_time``).

The response (:class:`DynamicSolver`) is the relaxed state minus a baseline
(``dynamic_baseline``): ``"relaxed"`` (default) the layer relaxed once more without load
under the same criterion, so that the part of the prepared layer's residual imbalance that
the relaxation removes is not counted as response; ``"static"`` the static layer itself.
How it is coarse-grained (``dynamic_geometry``): ``"baseline"`` (default) the change of
every contact force (after minus before; a contact present in one state only counts as zero
force in the other) on the baseline's geometry, as the linear response gives it (the
paper's "difference of the contact forces after and before"); ``"own"`` the stress after
minus the stress before, each with its own geometry (it also counts the static forces times
the change of the branch vectors, a term of order f_static / kn per contact).
"""
from __future__ import annotations

import math

import numpy as np

from ..contact_law import RELAXATION_SLIDING_TOL, on_cone
from ..dem.engine import GAMMA_RELAX, StaticCriterion
from ..dem.state import simulation_from_layer, simulation_from_state, state_dataset
from .coarse import Contacts, force_vectors, tn_components
from .solver import Block, ForceChanges, ResponseOptions

BASELINES = ("static", "relaxed")
GEOMETRIES = ("baseline", "own")
DYNAMIC_COUNTS = ("n_opened", "n_closed", "n_slid", "steps", "static")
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
    """Relaxed states for every (load grain, theta) (module docstring): ``result[g][m]``
    for ``load_grains[g]`` and ``thetas[m]`` (degrees) is a dict of the grain positions
    ``x``, ``y`` and the contacts ``contact_i``, ``contact_j``, ``nx``, ``ny``, ``fn``,
    ``ft`` after (Layer meaning), and ``diagnostics`` (``DYNAMIC_COUNTS``). ``max_time``
    (sqrt(<d>/g)) bounds each relaxation, ``force_tol`` (<m> g) overrides the criterion's
    per-grain force tolerance."""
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
    return simulation_from_state(state_dataset(sim))


def _at_limit(i, j, fn, ft, mu):
    """Pairs (low, high index) whose contact is loaded at the Coulomb limit (to
    RELAXATION_SLIDING_TOL)."""
    on = (fn > 0) & on_cone(fn, ft, mu, RELAXATION_SLIDING_TOL)
    return _pairs(np.asarray(i)[on], np.asarray(j)[on])


def _field(state, k):
    """Array ``k`` of a relaxed state (a mapping of arrays or a Layer-like Dataset)."""
    v = state[k]
    return np.asarray(v.values if hasattr(v, "values") else v)


def state_contacts(state, ys, L):
    """(Contacts, (f_t, f_n)) of a state: its contact geometry (depth below ``ys``, period
    ``L``, <d>) and the force of i on j per contact (<m> g, (t, n) frame)."""
    c = Contacts.from_arrays(_field(state, "x"), _field(state, "y"), _field(state, "contact_i"),
                             _field(state, "contact_j"), L, ys)
    fx, fy = force_vectors(_field(state, "nx"), _field(state, "ny"), _field(state, "fn"),
                           _field(state, "ft"))
    return c, tn_components(fx, fy)


def pair_forces(state):
    """Contacts of a state keyed ``lo * n + hi`` (sorted), with the force of grain lo on
    grain hi, simulation frame: (keys, fx, fy)."""
    i = _field(state, "contact_i").astype(np.int64)
    j = _field(state, "contact_j").astype(np.int64)
    fx, fy = force_vectors(_field(state, "nx"), _field(state, "ny"), _field(state, "fn"),
                           _field(state, "ft"))
    sgn = np.where(i < j, 1.0, -1.0)
    key = np.minimum(i, j) * _field(state, "x").size + np.maximum(i, j)
    o = np.argsort(key, kind="stable")
    return key[o], (sgn * fx)[o], (sgn * fy)[o]


def force_difference(base_state, state, ys, L, base_pairs=None):
    """Change of every contact force from ``base_state`` to ``state`` (a contact absent
    from one counts as zero force there), on the geometry of ``base_state``: the union of
    the two states' contacts, with the baseline positions. ``base_pairs``: the baseline's
    :func:`pair_forces`, when already known. Returns (Contacts, (d_t, d_n))."""
    k0, fx0, fy0 = pair_forces(base_state) if base_pairs is None else base_pairs
    k1, fx1, fy1 = pair_forces(state)
    keys = np.union1d(k0, k1)
    dfx = np.zeros(keys.size); dfy = np.zeros(keys.size)
    a, b = np.searchsorted(keys, k1), np.searchsorted(keys, k0)
    dfx[a] += fx1; dfy[a] += fy1
    dfx[b] -= fx0; dfy[b] -= fy0
    n = _field(base_state, "x").size
    c = Contacts.from_arrays(_field(base_state, "x"), _field(base_state, "y"), keys // n,
                             keys % n, L, ys)
    return c, tn_components(dfx, dfy)


_COUNT_NAMES = {"n_opened": "contacts opened during the relaxation",
                "n_closed": "contacts closed during the relaxation",
                "n_slid": "contacts that reached the Coulomb limit during the relaxation",
                "steps": "DEM steps of the relaxation",
                "static": "1 if the relaxation met the static criterion"}


class DynamicSolver:
    """Method ``"dynamic"``: relaxed states of :func:`respond_dynamic` minus a baseline
    (module docstring), with the options ``dynamic_baseline``, ``dynamic_geometry`` and
    ``relaxation`` (keyword arguments of :func:`respond_dynamic`; without ``force_tol``
    the criterion of :func:`response_criterion` for the overload, which the unloaded
    baseline is relaxed to as well)."""
    name = "dynamic"

    def __init__(self, layer_ds, options: ResponseOptions):
        if options.dynamic_baseline not in BASELINES:
            raise ValueError(f"dynamic_baseline must be 'static' or 'relaxed', got "
                             f"{options.dynamic_baseline!r}")
        if options.dynamic_geometry not in GEOMETRIES:
            raise ValueError(f"dynamic_geometry must be one of {GEOMETRIES}, got "
                             f"{options.dynamic_geometry!r}")
        self.ds = layer_ds
        self.options = options

    def point_loads(self, load_grains, thetas, F0) -> ForceChanges:
        ds, opt = self.ds, self.options
        ys = float(ds.attrs["y_surface"]); L = float(ds.attrs["L"])
        kw = dict(opt.relaxation)
        ramp = kw.get("ramp_time")           # checked by respond_dynamic
        if kw.get("force_tol") is None:
            # the baseline (F0 = 0) must be relaxed to the loads' criterion, which scales with F0
            kw["force_tol"] = response_criterion(ds, None, F0).force_tol
        own = opt.dynamic_geometry == "own"
        base_state = ds
        base = (Contacts.from_layer(ds),
                tn_components(*force_vectors(ds["nx"].values, ds["ny"].values,
                                             ds["fn"].values, ds["ft"].values)))
        if opt.dynamic_baseline == "relaxed":
            base_state = respond_dynamic(ds, load_grains[:1], [0.0], 0.0, **kw)[0][0]
            base = state_contacts(base_state, ys, L)
        res = respond_dynamic(ds, load_grains, thetas, F0, **kw)
        base_pairs = None if own else pair_forces(base_state)
        G, T = len(res), len(res[0])
        blocks = []
        counts = {k: np.full((G, T), -1, np.int64) for k in DYNAMIC_COUNTS}
        for g in range(G):
            row = []
            for m in range(T):
                st = res[g][m]
                if own:
                    c1, f1 = state_contacts(st, ys, L)
                else:
                    c1, f1 = force_difference(base_state, st, ys, L, base_pairs)
                row.append(Block(m, c1, *f1))
                for k, v in dict(st.get("diagnostics", {}) or {}).items():
                    if k in DYNAMIC_COUNTS:
                        counts[k][g, m] = int(v)
            blocks.append(row)
        info = {k: (_COUNT_NAMES[k] + " (-1: not reported)", "1", v) for k, v in counts.items()}
        attrs = {"dynamic_baseline": opt.dynamic_baseline, "dynamic_geometry": opt.dynamic_geometry,
                 "dynamic_force_tol": float(kw.get("force_tol") or float("nan")),
                 "ramp_time": float(RAMP_TIME if ramp is None else ramp)}
        return ForceChanges(blocks, info, attrs,
                            reference=(base[0], *base[1]) if own else None)
