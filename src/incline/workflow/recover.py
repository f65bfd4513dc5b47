"""Recovery of a workflow directory after its Snakemake was killed (SIGKILL, power cut).

A killed Snakemake leaves its lock files in ``.snakemake/locks`` and marks the jobs it
was running as incomplete. The next run then refuses to start ("Directory cannot be
locked") until ``snakemake --unlock``, and needs ``--rerun-incomplete`` to redo the jobs
that were cut. ``make run`` calls :func:`main` first, then Snakemake with
``--rerun-incomplete``; a kill at any moment therefore loses only the jobs that were
running (every output is written atomically, so none is left truncated).

The lock is removed only when no live Snakemake process has this directory as its
working directory (read from ``/proc``; elsewhere nothing is removed and the hint is
printed), so a run in progress is never unlocked from under itself.

    python -m incline.workflow.recover [DIR] [-- SNAKEMAKE ARGS for --unlock]
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path


def live_snakemake_pids(workdir: Path) -> list[int]:
    """PIDs of running processes whose command line names snakemake and whose working
    directory is ``workdir`` (empty where /proc is not available)."""
    proc = Path("/proc")
    if not proc.is_dir():
        return []
    target = workdir.resolve()
    out = []
    for entry in proc.iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            cmd = (entry / "cmdline").read_bytes().split(b"\0")
            cwd = Path(os.readlink(entry / "cwd")).resolve()
        except OSError:
            continue
        if cwd == target and any(b"snakemake" in os.path.basename(c) for c in cmd[:2]):
            out.append(int(entry.name))
    return sorted(out)


def stale_lock(workdir: Path) -> bool:
    """Whether ``workdir`` holds Snakemake lock files."""
    locks = workdir / ".snakemake" / "locks"
    return locks.is_dir() and any(locks.iterdir())


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    extra = []
    if "--" in argv:
        k = argv.index("--")
        argv, extra = argv[:k], argv[k + 1:]
    workdir = Path(argv[0] if argv else ".")
    if not stale_lock(workdir):
        return 0
    if not Path("/proc").is_dir():
        print("recover: .snakemake/locks is not empty; if no Snakemake runs here, "
              "run `snakemake --unlock` once", file=sys.stderr)
        return 0
    pids = live_snakemake_pids(workdir)
    if pids:
        print(f"recover: Snakemake is running in {workdir} (pid {pids[0]}): its lock is kept",
              file=sys.stderr)
        return 0
    snakemake = Path(sys.executable).parent / "snakemake"
    rc = subprocess.run([str(snakemake), "--unlock", *extra], cwd=workdir,
                        capture_output=True, text=True).returncode
    print(f"recover: removed the lock left by a Snakemake that was killed in {workdir}"
          + ("" if rc == 0 else f" (snakemake --unlock exited {rc})"), file=sys.stderr)
    return rc


if __name__ == "__main__":
    sys.exit(main())
