"""Fit of the orthotropic slab model to ensemble-averaged stress profiles (paper, Eq. DefDelta).

Input: a Profiles dataset (docs/conventions.md): ``sigma(theta, component, t)`` and
``sigma_std(theta, component, t)`` in units of F0 / h against t / h, attributes ``depth``
(units of h) and ``n_loads``, and optionally ``w_F`` (units of h, default 0): the standard
deviation of a Gaussian smoothing of the profiles along t (the coarse graining), which for
a linear model is the same as a Gaussian load of that width; and optionally ``L`` (with
``h``, both in <d>): a periodic layer of period L, for which the model is the sum over
images sigma(t + m L) (a Fourier series in q, exact), instead of the infinite slab. The fit minimizes

    Delta = sqrt( (1/N_p) sum_{ij, theta} sum_k ((sigma_num - sigma_elas) / dsigma)^2 )

over (tau, R, T, nu21), all theta and the three components at once, N_p being the number
of t points of one profile (the paper's normalization: Delta^2 sums the mean squared
normalized residual of every profile).

Search (Delta(tau) is multimodal, so the global minimum is looked for explicitly):

1. coarse: every COARSE_STEP degrees of tau, a local least-squares fit of (R, T, nu21)
   from each of a few starting materials; the best per tau is kept;
2. the 1-degree curve Delta(tau) (the paper's Fig. 3b): sweeping away from the coarse
   best on both sides, each tau is fitted from the previous tau's optimum and from the
   nearest coarse optimum, keeping the better;
3. refinement: (tau, R, T, nu21) together from the best grid point;
4. the map Delta(R, T) at the best tau and nu21 (Fig. 3a);
5. standard errors from a bootstrap over the independent samples (layers, or loads
   within the single layer; ``_resample_means``): each resampled mean profile is refitted locally
   (tau within +-BOOT_SPAN) from the full-data optimum and from the best other local
   minimum of Delta(tau), keeping the better (``_bootstrap``). The curvature of chi^2
   (``_uncertainty``) is kept as a diagnostic (``*_curvature_se``).

Materials are searched with E2 <= E1 (T <= 1): a material with T > 1 is the same as one
with 1/T and tau + 90 (axes swapped), so this keeps tau unique.
"""
from __future__ import annotations

import math
from collections import OrderedDict

import logging
import warnings

import numpy as np
import xarray as xr
from scipy.optimize import least_squares

from ..datasets import stamp
from ..io import attrs
from .model import COMPONENTS, MAX_PANELS, MIN_PANELS, _GL_W, _GL_X, make_slab, transfer
from .moduli import moduli

log = logging.getLogger(__name__)

COARSE_STEP = 10            # degrees between coarse tau values
T_BOUNDS = (1e-2, 1.0)      # E2/E1 searched
S_BOUND = 0.95              # |nu21| / sqrt(T) searched (1 - nu12 nu21 > 0 needs < 1)
LOG_G_BOUNDS = (math.log(0.02), math.log(50.0))   # log(R + nu21) = log(E2 / (2 G))
STARTS = ((0.5, 0.2, 0.8), (0.8, 0.2, 0.9), (0.4, 0.3, 1.6), (0.9, 0.3, 0.5))  # (T, s, R+nu21)
MAP_SIZE = 41               # points per axis of the Delta(R, T) map
# The fit's quadrature is looser than response_profiles' (truncation e^-20 ~ 2e-9 of the
# peak, 14 rad per 16-node panel: ~1e-8): far below any ensemble noise, twice as fast.
FIT_DECAY_CUTOFF = 20.0
FIT_PANEL_PHASE = 14.0
SWEEP_TOL = 1e-6            # relative tolerance of the local fits along Delta(tau)


# ---------------------------------------------------------------- input checks
def _profiles_arrays(ds: xr.Dataset):
    """Validated numpy arrays (theta, t, sigma, std, depth, n_loads) of a Profiles set."""
    for name in ("sigma", "sigma_std"):
        if name not in ds:
            raise ValueError(f"profiles dataset has no variable {name!r}")
    dims = {"theta", "component", "t"}
    for name in ("sigma", "sigma_std"):
        if set(ds[name].dims) != dims:
            raise ValueError(f"{name} must have dimensions (theta, component, t), "
                             f"not {ds[name].dims}")
    if "n_loads_used" in ds and "theta" in ds["n_loads_used"].dims:
        # incremental responses leave out loads without a quasi-static path, per theta:
        # an angle with fewer than 2 loads has no standard deviation and is not fitted
        used = np.asarray(ds["n_loads_used"].values)
        keep = used >= 2
        if not keep.any():
            raise ValueError(f"no overload angle has 2 or more loads (n_loads_used = "
                             f"{used.tolist()}): nothing to fit")
        if not keep.all():
            log.warning("theta %s left out of the fit: fewer than 2 loads (n_loads_used %s)",
                        ds["theta"].values[~keep].tolist(), used[~keep].tolist())
            ds = ds.isel(theta=np.flatnonzero(keep))
    comps = [str(c) for c in ds["component"].values]
    missing = [c for c in COMPONENTS if c not in comps]
    if missing:
        raise ValueError(f"profiles dataset lacks component(s) {missing}; needs nn, tn, tt")
    if len(set(comps)) != len(comps):
        raise ValueError(f"duplicate component labels {comps}")
    sel = {"component": list(COMPONENTS)}
    sig = ds["sigma"].sel(sel).transpose("theta", "component", "t")
    std = ds["sigma_std"].sel(sel).transpose("theta", "component", "t")
    if sig.shape != std.shape:
        raise ValueError(f"sigma {sig.shape} and sigma_std {std.shape} grids differ")
    t = np.asarray(ds["t"].values, dtype=float)
    theta = np.asarray(ds["theta"].values, dtype=float)
    if t.size < 5 or not np.all(np.isfinite(t)) or not np.all(np.diff(t) > 0):
        raise ValueError("t must be finite, strictly increasing, with at least 5 points")
    if theta.size < 1 or not np.all(np.isfinite(theta)) or len(set(theta)) != theta.size \
            or np.any(np.abs(theta) > 90):
        raise ValueError(f"theta must be distinct finite angles in [-90, 90], got {theta}")
    s, d = sig.values.astype(float), std.values.astype(float)
    for arr, name, cond in ((s, "sigma", np.isfinite(s)),
                            (d, "sigma_std", np.isfinite(d) & (d > 0))):
        if not np.all(cond):
            i = np.argwhere(~cond)[0]
            raise ValueError(
                f"{name} must be {'finite' if name == 'sigma' else 'finite and > 0'}: "
                f"{int((~cond).sum())} bad value(s), first at theta={theta[i[0]]}, "
                f"component={COMPONENTS[i[1]]}, t={t[i[2]]} (value {arr[tuple(i)]})")
    if "depth" not in ds.attrs:
        raise ValueError("profiles dataset has no 'depth' attribute (units of h)")
    depth = float(ds.attrs["depth"])
    if not 0 < depth <= 1:
        raise ValueError(f"depth attribute {depth} must be in (0, 1]")
    n_loads = float(ds.attrs.get("n_loads", float("nan")))
    if not (np.isfinite(n_loads) and n_loads >= 1):
        raise ValueError(f"n_loads attribute must be a count >= 1, got {ds.attrs.get('n_loads')!r}")
    w_F = float(ds.attrs.get("w_F", 0.0))
    if not (np.isfinite(w_F) and w_F >= 0):
        raise ValueError(f"w_F attribute {w_F} must be >= 0 (units of h)")
    period = None
    if "L" in ds.attrs and "h" in ds.attrs:
        period = float(ds.attrs["L"]) / float(ds.attrs["h"])
        if not (np.isfinite(period) and period > 0):
            raise ValueError(f"L / h = {period} must be positive")
    return theta, t, s, d, depth, n_loads, w_F, period


# ---------------------------------------------------------------- forward model on a grid
class SlabModel:
    """Profiles of many materials on one (theta, t) grid at one depth.

    The quadrature is the model's, with its length and panel count rounded up to
    levels (factors 2^(1/4)) so that the phase matrices cos(q t), sin(q t) are reused.
    """

    def __init__(self, theta, t, depth, w_F=0.0, period=None, cache=24):
        self.t = np.asarray(t, dtype=float)
        self.depth = float(depth)
        self.w_F = float(w_F)
        self.period = None if period is None else float(period)
        th = np.radians(np.asarray(theta, dtype=float))
        self.cs = np.stack([np.cos(th), np.sin(th)])          # (2, Ntheta)
        self.t_max = float(np.max(np.abs(self.t)))
        self._cache = OrderedDict()
        self._size = cache
        self.n_eval = 0

    @staticmethod
    def _level(x):
        return math.ceil(4 * math.log2(x))

    def _phase(self, slab):
        rate = slab.decay * self.depth
        lk = self._level(FIT_DECAY_CUTOFF / rate)
        lo = self._level(self.t_max + slab.ymax + rate)
        key = (lk, lo)
        if key in self._cache:
            self._cache.move_to_end(key)
            return self._cache[key]
        kmax, omega = 2.0 ** (lk / 4), 2.0 ** (lo / 4)
        if self.w_F > 0:
            kmax = min(kmax, math.sqrt(2 * FIT_DECAY_CUTOFF) / self.w_F)
        if self.period is not None:
            # periodic layer: the sum over images sigma(t + m P) is, by Poisson summation,
            # the Fourier series (1/P) sum_j beta(2 pi j / P) e^{2 pi i j t / P}
            dk = 2 * math.pi / self.period
            nodes = dk * np.arange(int(math.ceil(kmax / dk)) + 1)
            weights = np.full(nodes.size, dk / np.pi)
            weights[0] *= 0.5
        else:
            n = int(min(MAX_PANELS, max(MIN_PANELS, math.ceil(kmax * omega / FIT_PANEL_PHASE))))
            half = 0.5 * kmax / n
            mid = (np.arange(n) + 0.5) * 2 * half
            nodes = (mid[:, None] + half * _GL_X[None, :]).ravel()
            weights = np.tile(half * _GL_W, n) / np.pi
        weights = weights * np.exp(-0.5 * (self.w_F * nodes) ** 2)
        x = np.outer(nodes, self.t)
        entry = (nodes, weights, np.cos(x), np.sin(x))
        self._cache[key] = entry
        if len(self._cache) > self._size:
            self._cache.popitem(last=False)
        return entry

    def unit(self, tau, R, T, nu21):
        """(3, 2, Nt): components x (unit normal, unit tangential load)."""
        slab = make_slab(tau, R, T, nu21)
        nodes, weights, c, s = self._phase(slab)
        beta = (transfer(slab, nodes, self.depth) * weights[None, :, None])
        beta = beta.transpose(0, 2, 1).reshape(6, -1)
        self.n_eval += 1
        out = (np.einsum("ck,kt->ct", np.ascontiguousarray(beta.real), c)
               - np.einsum("ck,kt->ct", np.ascontiguousarray(beta.imag), s))
        return out.reshape(3, 2, -1)

    def profiles(self, tau, R, T, nu21):
        """(Ntheta, 3, Nt) sigma h / F0."""
        u = self.unit(tau, R, T, nu21)
        return np.einsum("clt,lk->kct", u, self.cs)


# ---------------------------------------------------------------- parametrization
def _to_material(x):
    """(T, s, g) -> (R, T, nu21) with nu21 = s sqrt(T), R + nu21 = e^g."""
    T, s, g = x
    nu21 = s * math.sqrt(T)
    return math.exp(g) - nu21, T, nu21


def _from_material(R, T, nu21):
    return np.array([T, nu21 / math.sqrt(T), math.log(R + nu21)])


_LB = np.array([T_BOUNDS[0], -S_BOUND, LOG_G_BOUNDS[0]])
_UB = np.array([T_BOUNDS[1], S_BOUND, LOG_G_BOUNDS[1]])


def _clip(x):
    return np.clip(x, _LB + 1e-9, _UB - 1e-9)


class _Objective:
    def __init__(self, model: SlabModel, sigma, std):
        self.model = model
        self.sigma = sigma
        self.inv = 1.0 / std
        self.n_p = sigma.shape[-1]

    def residuals(self, tau, R, T, nu21):
        return ((self.sigma - self.model.profiles(tau, R, T, nu21)) * self.inv).ravel()

    def delta(self, tau, R, T, nu21):
        r = self.residuals(tau, R, T, nu21)
        return math.sqrt(float(r @ r) / self.n_p)

    def fit_at_tau(self, tau, x0, max_nfev=60, tol=1e-8):
        """Best (T, s, g) at fixed tau from x0; returns (x, Delta)."""
        res = least_squares(lambda x: self.residuals(tau, *_to_material(x)), _clip(x0),
                            bounds=(_LB, _UB), method="trf", x_scale=[0.1, 0.1, 0.1],
                            diff_step=1e-6, xtol=tol, ftol=tol, max_nfev=max_nfev)
        return res.x, math.sqrt(2 * res.cost / self.n_p)

    def fit_all(self, tau0, x0, span=2.0, tol=(1e-10, 1e-12), max_nfev=200):
        """Refine (tau, T, s, g) together, tau within tau0 +- span."""
        lb = np.r_[tau0 - span, _LB]
        ub = np.r_[tau0 + span, _UB]
        p0 = np.r_[tau0, _clip(x0)]
        res = least_squares(lambda p: self.residuals(p[0], *_to_material(p[1:])), p0,
                            bounds=(lb, ub), method="trf", x_scale=[1.0, 0.1, 0.1, 0.1],
                            diff_step=1e-6, xtol=tol[0], ftol=tol[1], max_nfev=max_nfev)
        return res.x[0], res.x[1:], math.sqrt(2 * res.cost / self.n_p)


# ---------------------------------------------------------------- the search
def _search(obj: _Objective):
    coarse = np.arange(0, 180, COARSE_STEP, dtype=float)
    best_c = []
    for tau in coarse:
        trials = [_from_material(r_nu - s * math.sqrt(T), T, s * math.sqrt(T))
                  for T, s, r_nu in STARTS]
        # rank starts by Delta, locally fit the two best
        d0 = [obj.delta(tau, *_to_material(x)) for x in trials]
        order = np.argsort(d0)[:2]
        fits = [obj.fit_at_tau(tau, trials[i]) for i in order]
        best_c.append(min(fits, key=lambda f: f[1]))
    i0 = int(np.argmin([f[1] for f in best_c]))
    tau_grid = np.arange(0, 180, 1, dtype=float)
    X = np.empty((180, 3))
    D = np.empty(180)
    start = int(coarse[i0])
    X[start], D[start] = obj.fit_at_tau(coarse[i0], best_c[i0][0])
    for direction in (+1, -1):
        prev, before = X[start], X[start]
        for k in range(1, 91 if direction > 0 else 90):
            j = (start + direction * k) % 180
            near = int(round(j / COARSE_STEP)) % len(coarse)
            guess = _clip(2 * prev - before)        # linear extrapolation along tau
            cands = [obj.fit_at_tau(tau_grid[j], guess, max_nfev=30, tol=SWEEP_TOL)]
            # the nearest coarse optimum, if it is in a better basin than the warm start
            alt = best_c[near][0]
            if obj.delta(tau_grid[j], *_to_material(alt)) < cands[0][1]:
                cands.append(obj.fit_at_tau(tau_grid[j], alt, max_nfev=30, tol=SWEEP_TOL))
            X[j], D[j] = min(cands, key=lambda f: f[1])
            prev, before = X[j], prev
    return tau_grid, X, D


def _uncertainty(obj: _Objective, p_best, n_loads):
    """Standard errors of (tau, R, T, nu21) from the curvature of chi^2.

    chi^2 = sum ((num - elas) / (dsigma / sqrt(n_loads)))^2 uses the error of the mean;
    the Gauss-Newton covariance (J^T J)^-1 is scaled by the reduced chi^2 when that
    exceeds 1 (misfit larger than the noise). Neighbouring t points of coarse-grained
    profiles are correlated, so these errors are lower bounds.
    """
    scale = math.sqrt(n_loads)

    def r(p):
        return obj.residuals(*p) * scale

    steps = np.array([0.05, 1e-4, 1e-4, 1e-4])
    J = np.empty((obj.sigma.size, 4))
    for k in range(4):
        dp = np.zeros(4)
        dp[k] = steps[k]
        J[:, k] = (r(p_best + dp) - r(p_best - dp)) / (2 * steps[k])
    r0 = r(p_best)
    dof = max(1, r0.size - 4)
    chi2_red = float(r0 @ r0) / dof
    try:
        cov = np.linalg.inv(J.T @ J) * max(1.0, chi2_red)
    except np.linalg.LinAlgError:
        cov = np.full((4, 4), np.nan)
    return cov, chi2_red


BOOT_SPAN = 20.0            # degrees of tau a bootstrap refit may move from its start
BOOT_OTHER_BASIN = 15.0     # a second start: the best local minimum of Delta(tau) this far away
PARAMS = ("tau", "R", "T", "nu21", "G_over_E1", "E2_over_E1", "nu12")


def _local_minima(D):
    """Indices of the local minima of the periodic curve D (1-degree grid), best first."""
    idx = [i for i in range(D.size) if D[i] <= D[i - 1] and D[i] <= D[(i + 1) % D.size]]
    return sorted(idx, key=lambda i: D[i])


BOOT_LEVELS = ("layers", "layers+loads")


def _resample_means(profiles, theta, sigma, std, n_loads, n_boot, seed, levels="layers"):
    """Generator of ``n_boot`` resampled mean profiles (Ntheta, 3, Nt), and the method.

    With per-load profiles (``sigma_load``, ``layer_of_load`` of the Profiles dataset):
    layers drawn with replacement, each drawn layer with all its loads (``levels =
    "layers"``: the variance of the resampled mean is that of the grand mean, between- and
    within-layer parts included), or with its loads drawn again with replacement
    (``"layers+loads"``: counts the within-layer variance twice, a factor sqrt(2) on the
    errors for independent loads; conservative); with a single layer, its loads are drawn
    with replacement. NaN profiles
    (incremental loads without a quasi-static path) are left out of each mean, as in the
    ensemble. Without them: a parametric bootstrap, ``sigma + N(0, 1) sigma_std / sqrt(n_loads)``.
    The generator ``numpy.random.default_rng(seed)`` is consumed in a fixed order: the
    same seed gives the same resamples."""
    rng = np.random.default_rng(seed)
    if "sigma_load" in profiles and "layer_of_load" in profiles:
        sl = (profiles["sigma_load"].sel(theta=theta, component=list(COMPONENTS))
              .transpose("load", "theta", "component", "t").values.astype(float))
        lay = np.asarray(profiles["layer_of_load"].values)
        groups = [np.flatnonzero(lay == k) for k in np.unique(lay)]
        if levels not in BOOT_LEVELS:
            raise ValueError(f"bootstrap levels must be one of {BOOT_LEVELS}, got {levels!r}")
        many = len(groups) > 1
        inner = levels == "layers+loads" or not many
        method = ("bootstrap over the loads of the single layer" if not many else
                  f"bootstrap over {len(groups)} layers" + (", then loads within each drawn layer"
                                                            if inner else " (all loads of a drawn layer)"))

        def gen():
            for _ in range(n_boot):
                chosen = rng.integers(0, len(groups), len(groups)) if many else [0]
                idx = np.concatenate([groups[c][rng.integers(0, groups[c].size, groups[c].size)]
                                      if inner else groups[c] for c in chosen])
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", RuntimeWarning)   # all-NaN slices
                    m = np.nanmean(sl[idx], axis=0)
                yield np.where(np.isfinite(m), m, sigma)
        return gen(), method

    def gen_p():
        for _ in range(n_boot):
            yield sigma + rng.standard_normal(sigma.shape) * std / math.sqrt(n_loads)
    return gen_p(), "parametric bootstrap (no per-load profiles): sigma_std / sqrt(n_loads) noise"


def _bootstrap(obj, resamples, starts):
    """Warm-started local refits of (tau, T, s, g) to each resample, from each start
    ``(tau0, x0)`` (the full-data optimum first); the better refit is kept. Returns the
    (n_boot, 7) parameter samples (PARAMS order) and, per resample, the index of the start
    whose refit won."""
    full = obj.sigma
    out, won = [], []
    try:
        for s in resamples:
            obj.sigma = s
            fits = [obj.fit_all(t0, x0, span=BOOT_SPAN, tol=(1e-8, 1e-10), max_nfev=60)
                    for t0, x0 in starts]
            k = int(np.argmin([f[2] for f in fits]))
            tau, x, _ = fits[k]
            R, T, nu = _to_material(x)
            m = moduli(R, T, nu)
            out.append([tau, R, T, nu, m["G_over_E1"], m["E2_over_E1"], m["nu12"]])
            won.append(k)
    finally:
        obj.sigma = full
    return np.array(out).reshape(-1, len(PARAMS)), np.array(won, np.int64)


def _moduli_vec(p):
    m = moduli(p[1], p[2], p[3])
    return np.array([m["G_over_E1"], m["E2_over_E1"], m["nu12"]])


N_BOOT = 100                # bootstrap resamples (fit option)
BOOT_SEED = 0


def fit_profiles(profiles: xr.Dataset, *, map_size: int = MAP_SIZE, n_boot: int = N_BOOT,
                 boot_seed: int = BOOT_SEED, boot_levels: str = "layers") -> xr.Dataset:
    """Fit (tau, R, T, nu21) to a Profiles dataset; returns the fit dataset.

    Variables: best ``tau`` (degree), ``R``, ``T``, ``nu21``, moduli ``G_over_E1``,
    ``E2_over_E1``, ``nu12``, each with ``<name>_stderr`` (the bootstrap standard error over
    ``n_boot`` resamples of layers and loads, seed ``boot_seed``; NaN if ``n_boot`` < 2) and
    ``<name>_curvature_se`` (curvature of chi^2: a diagnostic, a lower bound); the samples
    ``bootstrap(boot, parameter)``; ``Delta_min``; ``Delta_tau(tau_grid)`` with ``R_tau``, ``T_tau``,
    ``nu21_tau`` (best material at each tau, Fig. 3b); ``Delta_RT(R_grid, T_grid)`` at the
    best tau and nu21 (Fig. 3a; NaN where (R, T, nu21) is not a material); and the model
    profiles ``sigma_fit(theta, component, t)``. Raises ValueError for bad input.
    """
    theta, t, sigma, std, depth, n_loads, w_F, period = _profiles_arrays(profiles)
    model = SlabModel(theta, t, depth, w_F, period)
    obj = _Objective(model, sigma, std)
    tau_grid, X, D = _search(obj)
    j = int(np.argmin(D))
    tau_b, x_b, d_b = obj.fit_all(tau_grid[j], X[j])
    if d_b > D[j]:                                  # keep the grid point if refinement lost
        tau_b, x_b, d_b = tau_grid[j], X[j], D[j]
    R_b, T_b, nu_b = _to_material(x_b)
    tau_b = float(tau_b % 180.0)
    p_best = np.array([tau_b, R_b, T_b, nu_b])
    cov, chi2_red = _uncertainty(obj, p_best, n_loads)
    # moduli errors by the delta method
    Jm = np.empty((3, 4))
    for k in range(4):
        dp = np.zeros(4)
        dp[k] = 1e-6 * max(1.0, abs(p_best[k]))
        Jm[:, k] = (_moduli_vec(p_best + dp) - _moduli_vec(p_best - dp)) / (2 * dp[k])
    cov_m = Jm @ cov @ Jm.T
    m = moduli(R_b, T_b, nu_b)

    # bootstrap: warm-started local refits from the optimum and from the best other basin
    if n_boot < 0:
        raise ValueError(f"n_boot must be >= 0, got {n_boot}")
    starts = [(tau_b, x_b)]
    others = [i for i in _local_minima(D)
              if abs((tau_grid[i] - tau_b + 90.0) % 180.0 - 90.0) >= BOOT_OTHER_BASIN]
    if others:
        starts.append((float(tau_grid[others[0]]), X[others[0]]))
    resamples, boot_method = _resample_means(profiles, theta, sigma, std, n_loads, n_boot,
                                             boot_seed, boot_levels)
    boot, won = _bootstrap(obj, resamples, starts)
    if boot.shape[0]:
        # tau is an axis (mod 180): samples unwrapped around the best value
        boot[:, 0] = tau_b + (boot[:, 0] - tau_b + 90.0) % 180.0 - 90.0
    best_vec = np.array([tau_b, R_b, T_b, nu_b, m["G_over_E1"], m["E2_over_E1"], m["nu12"]])
    boot_se = (boot.std(axis=0, ddof=1) if boot.shape[0] >= 2
               else np.full(len(PARAMS), np.nan))

    # the map Delta(R, T) at the best tau and nu21
    T_ax = np.linspace(max(T_BOUNDS[0], 0.5 * T_b), min(T_BOUNDS[1], 1.5 * T_b), map_size)
    half = max(0.5 * abs(R_b + nu_b), 0.1)
    R_ax = np.linspace(R_b - half, R_b + half, map_size)
    D_map = np.full((map_size, map_size), np.nan)
    for a, Rv in enumerate(R_ax):
        for b, Tv in enumerate(T_ax):
            if Tv > 0 and Rv + nu_b > 0 and nu_b * nu_b < Tv:
                D_map[a, b] = obj.delta(tau_b, Rv, Tv, nu_b)

    R_tau, T_tau, nu_tau = np.array([_to_material(x) for x in X]).T
    one = "1"
    out = xr.Dataset(
        coords={
            "tau_grid": ("tau_grid", tau_grid, attrs("degree", "orthotropic angle tau of the Delta(tau) curve")),
            "R_grid": ("R_grid", R_ax, attrs(one, "R of the Delta(R, T) map")),
            "T_grid": ("T_grid", T_ax, attrs(one, "T = E2/E1 of the Delta(R, T) map")),
            "theta": ("theta", theta, attrs("degree", "overload angle from +n towards +t")),
            "component": ("component", list(COMPONENTS), {"long_name": "stress component"}),
            "t": ("t", t, attrs(one, "tangential position t/h from the load point")),
        })
    scalars = {
        "tau": (tau_b, "degree", "orthotropic angle from +n to the stiff axis", math.sqrt(cov[0, 0])),
        "R": (R_b, one, "dimensionless R = E2 (1/G - nu12/E1 - nu21/E2)/2", math.sqrt(cov[1, 1])),
        "T": (T_b, one, "dimensionless T = E2/E1", math.sqrt(cov[2, 2])),
        "nu21": (nu_b, one, "Poisson coefficient nu21", math.sqrt(cov[3, 3])),
        "G_over_E1": (m["G_over_E1"], one, "shear modulus over stiff Young modulus G/E1",
                      math.sqrt(cov_m[0, 0])),
        "E2_over_E1": (m["E2_over_E1"], one, "soft over stiff Young modulus E2/E1",
                       math.sqrt(cov_m[1, 1])),
        "nu12": (m["nu12"], one, "Poisson coefficient nu12", math.sqrt(cov_m[2, 2])),
    }
    for k, (name, (v, u, ln, se)) in enumerate(scalars.items()):
        out[name] = ((), v, attrs(u, ln, ancillary_variables=f"{name}_stderr"))
        out[f"{name}_stderr"] = ((), float(boot_se[k]), attrs(
            u, f"standard error of {name}: {boot_method}, {boot.shape[0]} resamples",
            standard_name_modifier="standard_error"))
        out[f"{name}_curvature_se"] = ((), se, attrs(
            u, f"diagnostic only, not an uncertainty: curvature of chi^2 (Gauss-Newton) for "
               f"{name}, a lower bound (correlated points, systematic misfit)"))
    out["bootstrap"] = (("boot", "parameter"), boot, attrs(
        "1", f"refitted parameters of each resample ({boot_method}); tau unwrapped around "
             "the best tau (degree)"))
    out = out.assign_coords(parameter=("parameter", list(PARAMS), {"long_name": "fit parameter"}),
                            boot=("boot", np.arange(boot.shape[0]),
                                  attrs("1", "bootstrap resample index")))
    frac = float(np.mean(won > 0)) if won.size else float("nan")
    out["bootstrap_other_basin_fraction"] = ((), frac, attrs(
        "1", "fraction of resamples whose best refit started from the best other local "
             f"minimum of Delta(tau) (at least {BOOT_OTHER_BASIN} degrees away)"))
    out["Delta_min"] = ((), d_b, attrs(one, "minimum of Delta (Eq. DefDelta)"))
    out["chi2_reduced"] = ((), chi2_red, attrs(
        one, "reduced chi^2 with the errors of the mean sigma_std/sqrt(n_loads)"))
    out["Delta_tau"] = ("tau_grid", D, attrs(one, "Delta minimized over R, T, nu21 at each tau"))
    out["R_tau"] = ("tau_grid", R_tau, attrs(one, "best R at each tau"))
    out["T_tau"] = ("tau_grid", T_tau, attrs(one, "best T at each tau"))
    out["nu21_tau"] = ("tau_grid", nu_tau, attrs(one, "best nu21 at each tau"))
    out["Delta_RT"] = (("R_grid", "T_grid"), D_map, attrs(
        one, "Delta at the best tau and nu21 (NaN: not a material)"))
    out["sigma_fit"] = (("theta", "component", "t"), model.profiles(tau_b, R_b, T_b, nu_b),
                        attrs(one, "fitted elastic profile sigma_ij h / F0"))
    out.attrs.update({
        "title": "orthotropic elastic fit of stress-response profiles",
        "depth": depth, "w_F": w_F, "n_loads": n_loads,
        "period_over_h": period if period is not None else "none (infinite slab)", "n_points_per_profile": t.size,
        "uncertainty_method": boot_method,
        "n_boot": int(n_boot), "boot_seed": int(boot_seed),
        "bootstrap_starts_tau": [float(t0) for t0, _ in starts],
        "curvature_method": "curvature of chi^2 (Gauss-Newton), errors of the mean "
                            "sigma_std/sqrt(n_loads), scaled by reduced chi^2 when > 1 "
                            "(diagnostic: *_curvature_se)",
        "n_model_evaluations": model.n_eval,
    })
    for k in ("h", "n_layers", "prep", "alpha"):
        if k in profiles.attrs:
            out.attrs[k] = profiles.attrs[k]
    return stamp(out, "Fit")


def synthetic_profiles(*, tau, R, T, nu21, theta=(0.0, -60.0, 60.0), t=None, depth=1.0,
                       w_F=0.0, period=None, rel_std=0.3, n_loads=120, seed=0) -> xr.Dataset:
    """A Profiles dataset made by the forward model, with noise of an ensemble mean.

    sigma_std = rel_std * (largest |sigma_nn|), the same for every point (the spread of
    single-load DEM profiles is of that order); sigma = model + N(0, 1) sigma_std /
    sqrt(n_loads). For tests, benchmarks and examples.
    """
    if t is None:
        t = np.linspace(-3.0, 3.0, 61)
    t = np.asarray(t, dtype=float)
    theta = np.asarray(theta, dtype=float)
    model = SlabModel(theta, t, depth, w_F, period)
    clean = model.profiles(tau, R, T, nu21)
    std = np.full_like(clean, rel_std * np.abs(clean[:, 0, :]).max())
    rng = np.random.default_rng(seed)
    noisy = clean + rng.standard_normal(clean.shape) * std / math.sqrt(n_loads)
    dims = ("theta", "component", "t")
    return xr.Dataset(
        {"sigma": (dims, noisy, attrs("1", "mean stress response sigma_ij h / F0")),
         "sigma_std": (dims, std, attrs("1", "standard deviation of sigma_ij h / F0 over loads"))},
        coords={"theta": ("theta", theta, attrs("degree", "overload angle from +n towards +t")),
                "component": ("component", list(COMPONENTS), {"long_name": "stress component"}),
                "t": ("t", t, attrs("1", "tangential position t/h from the load point"))},
        attrs={"h": 1.0, "depth": float(depth), "w_F": float(w_F), "n_loads": int(n_loads),
               "n_layers": 10, "kind": "Profiles",
               "synthetic": f"tau={tau} R={R} T={T} nu21={nu21} seed={seed}",
               **({"L": float(period)} if period is not None else {})})
