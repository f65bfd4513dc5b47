"""Wall and CPU time of one layer per protocol (issue 4 targets: RL, AV < 2 min, GG < 3 min at
N = 3600; issue 17 lever 3: GG <= 45 s, AV <= 35 s, RL <= 15 s on one core).

Usage:
    python benchmarks/prepare_times.py [N] [PREPS] [ALPHA]
    python benchmarks/prepare_times.py N PREPS ALPHA --against SRC [--rounds R] [--out DIR]

Prints one line per protocol with outcome, h, phi_bulk, Z_bulk, simulated, wall and CPU time
(CPU time of this process: on a shared machine it is the fairer figure for one core).

``--against SRC``: the same layers (seed 0) prepared by another copy of the package (SRC, the
``src`` folder of, e.g., ``git archive main src | tar -x -C /tmp/main``) and by this one, each
in its own subprocess (NUMBA_NUM_THREADS=1), interleaved for R rounds, so that both see the
same machine load (after a warm-up layer of N = 100 each, so that compilation is not timed);
prints each run's CPU time and the ratio of the best CPU times.
``--out DIR``: write each layer to DIR/{this,against}/{PREP}_n{N}.nc, so that the two can be
compared bit for bit (a change of speed only must give the same files).
"""
import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"


def one(n: int, prep: str, alpha: float, out: str | None = None) -> dict:
    """Prepare one layer (seed 0) in this process; its figures and times."""
    import numba

    from incline.prepare import PrepareConfig, prepare_layer
    cfg = PrepareConfig(prep=prep, alpha=alpha, n_grains=n, seed=0)
    t = time.perf_counter()
    c = time.process_time()
    if out:
        from incline.prepare.api import prepare_to_file
        prepare_to_file(cfg, out)
        from incline.io import read_netcdf
        a = read_netcdf(out).attrs
    else:
        a = prepare_layer(cfg).attrs
    return dict(prep=prep, n=n, outcome=a["outcome"], h=float(a["h"]), phi=float(a["phi_bulk"]),
                Z=float(a["Z_bulk"]), sim_time=float(a["sim_time"]),
                wall=time.perf_counter() - t, cpu=time.process_time() - c,
                threads=numba.get_num_threads(),
                info={k[5:]: float(v) for k, v in a.items() if k.startswith("info_")})


def spawn(src: Path, n: int, prep: str, alpha: float, out: str | None) -> dict:
    env = dict(os.environ, NUMBA_NUM_THREADS="1", PYTHONPATH=str(src))
    cmd = [sys.executable, __file__, str(n), prep, str(alpha), "--worker"] + (["--out", out] if out else [])
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    if r.returncode != 0:
        raise RuntimeError(f"{prep} N={n} with {src} failed:\n{r.stderr[-3000:]}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("n", nargs="?", type=int, default=3600)
    p.add_argument("preps", nargs="?", default="RL,AV,GG")
    p.add_argument("alpha", nargs="?", type=float, default=0.0)
    p.add_argument("--against", help="src folder of the code to compare with (interleaved A/B)")
    p.add_argument("--rounds", type=int, default=1)
    p.add_argument("--out", help="folder for the layer files (with --against: one per code)")
    p.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    preps = a.preps.split(",")
    if a.worker:
        print(json.dumps(one(a.n, preps[0], a.alpha, a.out)))
        return
    if not a.against:
        import numba
        print(f"N={a.n} alpha={a.alpha} threads={numba.get_num_threads()}")
        for prep in preps:
            out = str(Path(a.out) / f"{prep}_n{a.n}.nc") if a.out else None
            r = one(a.n, prep, a.alpha, out)
            info = " ".join(f"{k}={v:.3g}" for k, v in r["info"].items())
            print(f"{prep}: {r['outcome']} h={r['h']:.2f} phi_bulk={r['phi']:.3f} Z_bulk={r['Z']:.2f} "
                  f"sim_time={r['sim_time']:.1f} wall={r['wall']:.1f}s cpu={r['cpu']:.1f}s  {info}",
                  flush=True)
        return
    codes = {"against": Path(a.against), "this": SRC}
    print(f"N={a.n} alpha={a.alpha} one thread; against = {a.against}, this = {SRC}; "
          f"load average {' '.join(f'{v:.2f}' for v in os.getloadavg())}", flush=True)
    for prep in preps:   # warm-up: numba compiles (or loads its cache) outside the timings
        for src in codes.values():
            spawn(src, 100, prep, a.alpha, None)
    for prep in preps:
        best = {}
        for rnd in range(a.rounds):
            for name, src in codes.items():
                out = None
                if a.out:
                    (Path(a.out) / name).mkdir(parents=True, exist_ok=True)
                    out = str(Path(a.out) / name / f"{prep}_n{a.n}.nc")
                    if os.path.exists(out):
                        os.remove(out)
                r = spawn(src, a.n, prep, a.alpha, out)
                best[name] = min(best.get(name, r["cpu"]), r["cpu"])
                print(f"{prep} round {rnd} {name:>7}: {r['outcome']} h={r['h']:.2f} "
                      f"phi_bulk={r['phi']:.4f} wall={r['wall']:.1f}s cpu={r['cpu']:.1f}s", flush=True)
        print(f"{prep} N={a.n}: best CPU this {best['this']:.1f} s, against {best['against']:.1f} s, "
              f"ratio {best['against'] / best['this']:.2f}x", flush=True)


if __name__ == "__main__":
    main()
