"""Table 1 of the paper (alpha, prep, G/E1, E2/E1, nu21, tau) from the summary, as CSV (with
standard errors and ensemble sizes), Markdown and LaTeX."""
from __future__ import annotations

import csv
import math
from pathlib import Path

from ._common import fitted_alphas, preps

COLUMNS = ("G_over_E1", "E2_over_E1", "nu21", "tau")
HEADERS = {"G_over_E1": "G/E1", "E2_over_E1": "E2/E1", "nu21": "nu21", "tau": "tau (deg)"}
LATEX = {"G_over_E1": "$G/E_1$", "E2_over_E1": "$E_2/E_1$", "nu21": r"$\nu_{21}$",
         "tau": r"$\tau$"}
DIGITS = {"G_over_E1": 3, "E2_over_E1": 2, "nu21": 2, "tau": 0}
# the same numbers of the direct elastic tensor (incline elastic-direct), where collected
DIRECT = {c: f"{c}_direct" for c in COLUMNS}


def table1_rows(ds):
    """One row per fitted (alpha, prep), alpha ascending then preparation order."""
    rows = []
    alphas = sorted({a for p in preps(ds) for a in fitted_alphas(ds, p)})
    for a in alphas:
        for p in preps(ds):
            if a not in fitted_alphas(ds, p):
                continue
            sel = dict(prep=p, alpha=a)
            row = {"alpha": a, "prep": p}
            for c in COLUMNS:
                row[c] = float(ds[c].sel(**sel))
                row[f"{c}_stderr"] = float(ds[f"{c}_stderr"].sel(**sel))
            for c in COLUMNS:
                dn = DIRECT[c]
                row[dn] = float(ds[dn].sel(**sel)) if dn in ds else math.nan
                row[f"{dn}_stderr"] = (float(ds[f"{dn}_stderr"].sel(**sel))
                                       if f"{dn}_stderr" in ds else math.nan)
            for c in ("n_layers_profiles", "n_loads", "Delta_min"):
                row[c] = float(ds[c].sel(**sel)) if c in ds else math.nan
            rows.append(row)
    return rows


def _pm(v, e, d):
    if not math.isfinite(v):
        return "–"
    s = f"{v:.{d}f}"
    if math.isfinite(e):
        s += f" ± {e:.{max(d, 1) if d else 0}f}"
    return s


def write_table1(ds, outdir):
    """Write table1.csv, table1.md and table1.tex under ``outdir``; returns the paths."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    rows = table1_rows(ds)
    fields = (["alpha", "prep"] + [x for c in COLUMNS for x in (c, f"{c}_stderr")]
              + ["n_layers_profiles", "n_loads", "Delta_min"]
              + [x for c in COLUMNS for x in (DIRECT[c], f"{DIRECT[c]}_stderr")])
    paths = [outdir / "table1.csv", outdir / "table1.md", outdir / "table1.tex"]
    with open(paths[0], "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k]) for k in fields})
    direct = any(math.isfinite(r[DIRECT["tau"]]) for r in rows)
    dcols = ("tau", "E2_over_E1", "G_over_E1") if direct else ()
    md = ["| alpha | prep. | " + " | ".join(HEADERS[c] for c in COLUMNS) + " | layers | loads |"
          + "".join(f" {HEADERS[c]}, direct |" for c in dcols),
          "|---|---|" + "---|" * (len(COLUMNS) + 2 + len(dcols))]
    for r in rows:
        md.append(f"| {r['alpha']:g}° | {r['prep']} | "
                  + " | ".join(_pm(r[c], r[f"{c}_stderr"], DIGITS[c]) for c in COLUMNS)
                  + f" | {r['n_layers_profiles']:.0f} | {r['n_loads']:.0f} |"
                  + "".join(f" {_pm(r[DIRECT[c]], r[DIRECT[c] + '_stderr'], DIGITS[c])} |"
                            for c in dcols))
    if not rows:
        md.append("| – | – | " + " | ".join("–" for _ in COLUMNS) + " | 0 | 0 |")
    scale = ds.attrs.get("scale", "")
    md.append("")
    md.append(f"Elastic parameters of the fits (scale `{scale}`), ± one standard error "
              "(bootstrap over the layers, each with all its loads; a single layer: over its "
              "loads)." + (" Direct: the same numbers of the tangent-stiffness tensor of the "
                           "layers' bulk (bootstrap over layers)." if direct else ""))
    paths[1].write_text("\n".join(md) + "\n")
    tex = [r"\begin{tabular}{|c|c|c|c|c|c|}", r"\hline",
           r"$\alpha$ & prep. & " + " & ".join(LATEX[c] for c in COLUMNS) + r" \\", r"\hline"]
    last = None
    for r in rows:
        a = f"${r['alpha']:g}^\\circ$" if r["alpha"] != last else ""
        if r["alpha"] != last and last is not None:
            tex.append(r"\hline")
        last = r["alpha"]
        vals = []
        for c in COLUMNS:
            v = r[c]
            txt = "--" if not math.isfinite(v) else f"{v:.{DIGITS[c]}f}"
            vals.append(f"${txt}^\\circ$" if c == "tau" and math.isfinite(v) else txt)
        tex.append(f"{a} & {r['prep']} & " + " & ".join(vals) + r" \\")
    tex += [r"\hline", r"\end{tabular}"]
    paths[2].write_text("\n".join(tex) + "\n")
    return paths
