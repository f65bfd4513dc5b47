"""``incline fit PROFILES.nc --out FIT.nc``: the orthotropic elastic fit of one Profiles
dataset (one prep, one alpha), see :func:`incline.elastic.fit.fit_profiles`."""
from __future__ import annotations

from ..parameters import add_option
from .fit import MAP_SIZE


def run_fit(args) -> int:
    from ..datasets import read
    from ..io import check_output, write_netcdf
    from .fit import fit_profiles

    check_output(args.out)
    profiles = read(args.profiles, "Profiles")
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
    add_option(p, "map_size", default=MAP_SIZE)
    add_option(p, "n_boot")
    add_option(p, "boot_seed")
    p.add_argument("--boot-levels", choices=("layers", "layers+loads"), default="layers",
                   help="resample the layers with all their loads (default), or also the "
                        "loads within each drawn layer (conservative: within-layer variance "
                        "counted twice); a single layer: its loads")
    p.set_defaults(func=run_fit)
    return p
