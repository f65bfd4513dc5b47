#!/usr/bin/env bash
# A one-node SLURM cluster with accounting on this machine, started without systemd, for
# tests/test_slurm.py (and for trying the slurm profile by hand).  Idempotent: packages are
# installed only when missing, and a daemon already started by this script is left running.
#
#   tests/slurm/setup.sh     start (or check) the cluster; prints the state directory
#   tests/slurm/stop.sh      cancel its jobs and stop the daemons this script started, by PID
#
# Debian bookworm's packages (Slurm 22.05, munge 0.5, MariaDB 10.11), run as root.  Everything
# but the two config files and munge's socket lives in $INCLINE_SLURM_DIR (default
# /var/lib/incline-slurm): a munge key, a MariaDB data directory on a loopback port of its own,
# spool, logs and PIDs.  The configs must be /etc/slurm/{slurm,slurmdbd}.conf, since the
# plugin's job step drops SLURM_CONF from the environment of its nested srun; a config there not
# written by this script is never touched.  Munge's socket must be the default one
# (/run/munge/munge.socket.2): sacctmgr ignores AuthInfo=socket= on its way to slurmdbd.  A
# munged already answering there is used as it is.
#
# Exit status: 0 the cluster is up (its node idle, or busy with jobs); 3 it cannot be run here
# (not root, no apt-get, packages not installable, a foreign /etc/slurm config), reason on
# stderr; other: a daemon failed to start (see $INCLINE_SLURM_DIR/log).
set -euo pipefail

STATE=${INCLINE_SLURM_DIR:-/var/lib/incline-slurm}
CLUSTER=incline
ACCOUNT=incline
PARTITION=debug
HOST=$(hostname -s)
CTLD_PORT=16817 SLURMD_PORT=16818 DBD_PORT=16819 DB_PORT=16806
DB_PASS=incline-test
MARK="# written by incline tests/slurm/setup.sh"
PACKAGES=(munge slurm-client slurmctld slurmd slurmdbd mariadb-server mariadb-client)

cannot() { echo "slurm setup: cannot run here: $*" >&2; exit 3; }
say() { echo "slurm setup: $*" >&2; }

[ "$(id -u)" = 0 ] || cannot "needs root (it installs packages and runs the daemons as root)"

# --- packages ---------------------------------------------------------------------------
missing=()
for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
    command -v apt-get >/dev/null || cannot "apt-get not found (needs: ${missing[*]})"
    say "installing ${missing[*]}"
    # keep the packages' maintainer scripts from starting services (no init system here)
    policy=/usr/sbin/policy-rc.d own_policy=0
    if [ ! -e $policy ]; then
        printf '#!/bin/sh\nexit 101\n' > $policy && chmod 755 $policy && own_policy=1
    fi
    export DEBIAN_FRONTEND=noninteractive
    ok=1
    apt-get update -qq >&2 || ok=0
    [ $ok = 1 ] && { apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2 || ok=0; }
    [ $own_policy = 1 ] && rm -f $policy
    [ $ok = 1 ] || cannot "apt-get could not install ${missing[*]}"
fi

# --- configuration ----------------------------------------------------------------------
mkdir -p /etc/slurm "$STATE"/{log,pids,munge,ctld,slurmd,db}
chmod 711 "$STATE/munge"
for f in /etc/slurm/slurm.conf /etc/slurm/slurmdbd.conf; do
    if [ -e $f ] && ! grep -qF "$MARK" $f; then
        cannot "$f exists and was not written by this script (a real cluster's?); not touching it"
    fi
done

ncpu=$(nproc)
mem_mb=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 ))
real_mb=$(( mem_mb / 2 ))                      # below the machine's, so slurmd accepts the node
def_mb=$(( real_mb / ncpu < 1000 ? real_mb / ncpu : 1000 ))

cat > /etc/slurm/slurm.conf.new <<CONF
$MARK
ClusterName=$CLUSTER
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/slurmd
SlurmctldPidFile=$STATE/ctld/slurmctld.pid
SlurmdPidFile=$STATE/slurmd/slurmd.pid
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
# no systemd, no cgroups
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
# without it a job that asks for no memory takes the whole node
DefMemPerCPU=$def_mb
SchedulerType=sched/backfill
ReturnToService=2
KillWait=5
InactiveLimit=0
# accounting through slurmdbd, so that sacct (the plugin's status command) sees the jobs
AccountingStorageType=accounting_storage/slurmdbd
AccountingStorageHost=127.0.0.1
AccountingStoragePort=$DBD_PORT
AccountingStoreFlags=job_comment
JobAcctGatherType=jobacct_gather/linux
JobCompType=jobcomp/none
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$ncpu RealMemory=$real_mb State=UNKNOWN
PartitionName=$PARTITION Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF
mv /etc/slurm/slurm.conf.new /etc/slurm/slurm.conf

umask 077
cat > /etc/slurm/slurmdbd.conf.new <<CONF
$MARK
AuthType=auth/munge
DbdHost=localhost
DbdAddr=127.0.0.1
DbdPort=$DBD_PORT
SlurmUser=root
PidFile=$STATE/db/slurmdbd.pid
LogFile=$STATE/log/slurmdbd.log
StorageType=accounting_storage/mysql
StorageHost=127.0.0.1
StoragePort=$DB_PORT
StorageUser=slurm
StoragePass=$DB_PASS
StorageLoc=slurm_acct_db
CONF
umask 022
chown root:root /etc/slurm/slurmdbd.conf.new
chmod 600 /etc/slurm/slurmdbd.conf.new
mv /etc/slurm/slurmdbd.conf.new /etc/slurm/slurmdbd.conf

# --- daemons ----------------------------------------------------------------------------
running() {  # running NAME: the daemon this script started as NAME is alive
    local f=$STATE/pids/$1.pid
    [ -s "$f" ] && kill -0 "$(cat "$f")" 2>/dev/null \
        && grep -q "$2" "/proc/$(cat "$f")/cmdline" 2>/dev/null
}
start() {  # start NAME PATTERN COMMAND...: run COMMAND in the foreground, detached; record its PID
    local name=$1 pattern=$2; shift 2
    if running "$name" "$pattern"; then say "$name already running (PID $(cat "$STATE/pids/$name.pid"))"; return; fi
    setsid "$@" </dev/null >>"$STATE/log/$name.out" 2>&1 &
    echo $! > "$STATE/pids/$name.pid"
    say "started $name (PID $!)"
}
wait_for() {  # wait_for WHAT SECONDS COMMAND...
    local what=$1 end=$(( SECONDS + $2 )); shift 2
    while [ $SECONDS -lt $end ]; do
        "$@" >/dev/null 2>&1 && return 0
        sleep 0.25
    done
    tail -n 20 "$STATE"/log/* >&2 || true
    say "timed out waiting for $what; logs in $STATE/log"
    exit 1
}

# munge, with a key of its own, on the default socket (unless a munged already answers there)
munge_ok() { timeout 5 munge -n 2>/dev/null | timeout 5 unmunge >/dev/null 2>&1; }
if running munged munged || ! munge_ok; then
    [ -s "$STATE/munge/munge.key" ] || mungekey --create --keyfile="$STATE/munge/munge.key" >&2
    chmod 600 "$STATE/munge/munge.key"
    mkdir -p /run/munge && chmod 755 /run/munge
    start munged munged /usr/sbin/munged --foreground --force \
        --key-file="$STATE/munge/munge.key" --pid-file="$STATE/munge/munged.pid" \
        --log-file="$STATE/log/munged.log" --seed-file="$STATE/munge/munged.seed"
    wait_for munged 20 munge_ok
else
    say "using the munged already running"
fi

# MariaDB, its own data directory on a loopback port
mysql_sock=$STATE/db/mysqld.sock
if [ ! -d "$STATE/db/data/mysql" ]; then
    mariadb-install-db --no-defaults --datadir="$STATE/db/data" --user=root \
        --auth-root-authentication-method=socket --skip-test-db >>"$STATE/log/mariadb-install.out" 2>&1
fi
start mariadbd mariadbd /usr/sbin/mariadbd --no-defaults --datadir="$STATE/db/data" \
    --socket="$mysql_sock" --pid-file="$STATE/db/mariadbd.pid" --port=$DB_PORT \
    --bind-address=127.0.0.1 --skip-name-resolve --user=root --innodb-buffer-pool-size=64M \
    --innodb-lock-wait-timeout=900 --log-error="$STATE/log/mariadb.log"
wait_for mariadbd 60 timeout 10 mariadb --no-defaults --socket="$mysql_sock" -uroot -e "SELECT 1"
mariadb --no-defaults --socket="$mysql_sock" -uroot -e "
    CREATE USER IF NOT EXISTS 'slurm'@'127.0.0.1' IDENTIFIED BY '$DB_PASS';
    GRANT ALL ON slurm_acct_db.* TO 'slurm'@'127.0.0.1';"

# slurmdbd, then the cluster, an account and root's association in it
start slurmdbd slurmdbd /usr/sbin/slurmdbd -D
wait_for slurmdbd 60 timeout 10 sacctmgr -n list cluster
sacctmgr -n -P list cluster format=cluster | grep -qx $CLUSTER \
    || sacctmgr -i add cluster $CLUSTER >&2
sacctmgr -n -P list account format=account | grep -qx $ACCOUNT \
    || sacctmgr -i add account $ACCOUNT cluster=$CLUSTER description="incline tests" organization=incline >&2
sacctmgr -n -P list assoc user=root account=$ACCOUNT format=account | grep -qx $ACCOUNT \
    || sacctmgr -i add user root account=$ACCOUNT cluster=$CLUSTER >&2
sacctmgr -i modify user root set defaultaccount=$ACCOUNT >/dev/null 2>&1 || true

# the controller and the node
start slurmctld slurmctld /usr/sbin/slurmctld -D
wait_for slurmctld 60 timeout 10 scontrol ping
start slurmd slurmd /usr/sbin/slurmd -D -N "$HOST"
# up: idle, or already running jobs (another session may have submitted some); a trailing *
# (not responding), down, drained or unknown is not up
node_up() { sinfo -h -n "$HOST" -o %T 2>/dev/null | grep -qxE 'idle|mixed|allocated|completing'; }
end=$(( SECONDS + 60 ))
while [ $SECONDS -lt $end ]; do
    node_up && break
    state=$(timeout 10 sinfo -h -n "$HOST" -o %T 2>/dev/null || true)
    case $state in down*|drain*) scontrol update nodename="$HOST" state=resume >/dev/null 2>&1 || true ;; esac
    sleep 0.5
done
if ! node_up; then
    tail -n 20 "$STATE"/log/slurm*.log >&2
    say "node $HOST not up after 60 s: $(sinfo -h -N -o '%N %T %E' 2>&1)"
    exit 1
fi
say "node $HOST $(sinfo -h -n "$HOST" -o %T): partition $PARTITION, account $ACCOUNT, $ncpu CPUs, ${real_mb} MB"
echo "$STATE"
