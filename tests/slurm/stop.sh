#!/usr/bin/env bash
# Stop the cluster of tests/slurm/setup.sh: cancel its jobs, then end the daemons it started,
# by the PIDs it recorded (slurmd, slurmctld, slurmdbd, mariadbd, munged), TERM then KILL.
set -uo pipefail
STATE=${INCLINE_SLURM_DIR:-/var/lib/incline-slurm}
[ -d "$STATE/pids" ] || exit 0

alive() { [ -s "$STATE/pids/$1.pid" ] && kill -0 "$(cat "$STATE/pids/$1.pid")" 2>/dev/null; }

if alive slurmctld; then
    jobs=$(squeue -h -o %i 2>/dev/null)
    if [ -n "$jobs" ]; then
        scancel $jobs 2>/dev/null
        for _ in $(seq 40); do [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break; sleep 0.25; done
    fi
fi
for name in slurmd slurmctld slurmdbd mariadbd munged; do
    f=$STATE/pids/$name.pid
    [ -s "$f" ] || continue
    pid=$(cat "$f")
    if kill -0 "$pid" 2>/dev/null; then
        kill -TERM "$pid"
        for _ in $(seq 60); do kill -0 "$pid" 2>/dev/null || break; sleep 0.25; done
        kill -0 "$pid" 2>/dev/null && { echo "slurm stop: $name (PID $pid) ignored TERM, killing" >&2; kill -KILL "$pid"; }
        echo "slurm stop: stopped $name (PID $pid)" >&2
    fi
    rm -f "$f"
done
