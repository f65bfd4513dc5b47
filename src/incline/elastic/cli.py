"""``incline fit PROFILES.nc --out FIT.nc``: the orthotropic elastic fit of one Profiles
dataset (one prep, one alpha), see :func:`incline.elastic.fit.fit_profiles`."""
from __future__ import annotations


def run_fit(args) -> int:
    from ..io import read_netcdf, write_netcdf
    from .fit import fit_profiles

    profiles = read_netcdf(args.profiles)
    fit = fit_profiles(profiles, map_size=args.map_size, n_boot=args.n_boot,
                       boot_seed=args.boot_seed, boot_levels=args.boot_levels)
    wildcards = {k: profiles.attrs[k] for k in ("prep", "alpha") if k in profiles.attrs}
    write_netcdf(fit, args.out, **wildcards)
    print(f"tau = {float(fit['tau']):.1f} +- {float(fit['tau_stderr']):.1f} deg, "
          f"G/E1 = {float(fit['G_over_E1']):.3f}, E2/E1 = {float(fit['E2_over_E1']):.3f}, "
          f"nu21 = {float(fit['nu21']):.3f}, Delta_min = {float(fit['Delta_min']):.3f} "
          f"-> {args.out}")
    return 0


def register(sub):
    p = sub.add_parser("fit", help="fit the orthotropic elastic slab model to stress profiles",
                       description="Fit the orthotropic slab model (tau, R, T, nu21) to one "
                                   "Profiles dataset (one prep, one alpha); see docs/elastic.md.")
    p.add_argument("profiles", help="Profiles dataset (netCDF): sigma, sigma_std over "
                                    "theta, component, t; attributes depth, n_loads")
    p.add_argument("--out", required=True, help="fit dataset to write (netCDF)")
    p.add_argument("--map-size", type=int, default=41,
                   help="points per axis of the Delta(R, T) map (default 41)")
    p.add_argument("--n-boot", type=int, default=100,
                   help="bootstrap resamples (over layers, see --boot-levels) for the "
                        "standard errors (default 100; 0: none, errors NaN)")
    p.add_argument("--boot-seed", type=int, default=0,
                   help="seed of the bootstrap resamples (default 0)")
    p.add_argument("--boot-levels", choices=("layers", "layers+loads"), default="layers",
                   help="resample the layers with all their loads (default), or also the "
                        "loads within each drawn layer (conservative: within-layer variance "
                        "counted twice); a single layer: its loads")
    p.set_defaults(func=run_fit)
    return p
