#!/usr/bin/env bash
# A single-node SLURM on localhost, from Debian 12's packages, for testing granjump's
# SLURM profile for real (no accounting database: Snakemake must poll with squeue).
#
#   ci/slurm/slurm-local.sh start    install if needed, configure, start, smoke-test
#   ci/slurm/slurm-local.sh stop     stop only the daemons this script started (by PID)
#   ci/slurm/slurm-local.sh status   what runs, what this script started
#
# Must run as root. Environment:
#   SLURM_LOCAL_STATE      state folder: PIDs of daemons we started, spool, daemon logs
#                          (default /tmp/granjump-slurm)
#   SLURM_LOCAL_PARTITION  the one partition's name (default debug)
#   SLURM_LOCAL_INSTALL    1 (default): apt-get install the packages when a binary is
#                          missing; 0: fail instead
#
# What it never does: purge or autoremove packages (libmunge2 has dependants on shared
# machines), stop a daemon it did not start, or use systemd. Packages, /etc/slurm/slurm.conf
# and the munge key stay after `stop`. Every wait is bounded.
set -euo pipefail

STATE=${SLURM_LOCAL_STATE:-/tmp/granjump-slurm}
PARTITION=${SLURM_LOCAL_PARTITION:-debug}
INSTALL=${SLURM_LOCAL_INSTALL:-1}
CONF=/etc/slurm/slurm.conf
MARK="# written by granjump ci/slurm/slurm-local.sh"
PKGS=(slurmctld slurmd slurm-client munge)

say() { printf 'slurm-local: %s\n' "$*"; }
die() { printf 'slurm-local: ERROR: %s\n' "$*" >&2; exit 1; }

need_root() { [[ $(id -u) -eq 0 ]] || die "must run as root (it starts munged, slurmctld, slurmd)"; }

# ---------------------------------------------------------------- install
install_packages() {
    local missing=0 b
    for b in munged slurmctld slurmd sbatch squeue sinfo srun scontrol; do
        command -v "$b" >/dev/null 2>&1 || missing=1
    done
    if [[ $missing -eq 0 ]]; then
        return 0
    fi
    [[ $INSTALL == 1 ]] || die "SLURM or munge binaries missing and SLURM_LOCAL_INSTALL=0"
    command -v apt-get >/dev/null || die "no apt-get: install ${PKGS[*]} yourself"
    say "installing ${PKGS[*]} (Debian 12: slurm 22.05.8, munge 0.5.15)"
    timeout 300 apt-get update -q >/dev/null
    # the postinst says "policy-rc.d denied execution of start": harmless, nothing is started
    DEBIAN_FRONTEND=noninteractive timeout 600 \
        apt-get install -y -q --no-install-recommends "${PKGS[@]}" >/dev/null
    for b in munged slurmctld slurmd sbatch squeue; do
        command -v "$b" >/dev/null || die "$b still missing after apt-get install"
    done
}

# ---------------------------------------------------------------- helpers
# is_ours NAME: the PID recorded for NAME still runs the expected program
recorded_pid() { [[ -s $STATE/pids/$1.pid ]] && cat "$STATE/pids/$1.pid" || true; }
alive_as() {  # alive_as PID COMM
    local pid=$1 comm=$2
    [[ -n $pid && -r /proc/$pid/comm ]] && [[ $(cat "/proc/$pid/comm") == "$comm" ]]
}
running_any() {  # running_any COMM: any process of that name (detection only, never for killing)
    local f
    for f in /proc/[0-9]*/comm; do
        [[ $(cat "$f" 2>/dev/null) == "$1" ]] && return 0
    done
    return 1
}

wait_for() {  # wait_for SECONDS DESCRIPTION CMD...
    local secs=$1 what=$2; shift 2
    local t0=$SECONDS
    until "$@" >/dev/null 2>&1; do
        (( SECONDS - t0 >= secs )) && return 1
        sleep 0.5
    done
    say "$what (after $((SECONDS - t0)) s)"
}

# ---------------------------------------------------------------- munge
munge_ok() { timeout 5 munge -n 2>/dev/null | timeout 5 unmunge >/dev/null 2>&1; }

start_munge() {
    local mine
    mine=$(recorded_pid munged)
    if alive_as "$mine" munged && munge_ok; then
        say "munged already runs (ours, PID $mine)"
        return 0
    fi
    if munge_ok; then
        say "munged already answers; using it (not ours, will not stop it)"
        return 0
    fi
    running_any munged && die "a munged runs but does not answer; fix or stop it first"
    if [[ ! -s /etc/munge/munge.key ]]; then
        say "creating /etc/munge/munge.key"
        install -d -o munge -g munge -m 0700 /etc/munge
        if command -v mungekey >/dev/null; then
            runuser -u munge -- mungekey --create --keyfile=/etc/munge/munge.key
        else
            dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key status=none
        fi
    fi
    chown munge:munge /etc/munge /etc/munge/munge.key
    chmod 0700 /etc/munge
    chmod 0400 /etc/munge/munge.key
    install -d -o munge -g munge -m 0755 /run/munge
    install -d -o munge -g munge -m 0700 /var/lib/munge /var/log/munge
    runuser -u munge -- munged
    wait_for 15 "munged answers" munge_ok || die "munged did not answer within 15 s (see /var/log/munge/munged.log)"
    local pid
    pid=$(cat /run/munge/munged.pid 2>/dev/null || true)
    alive_as "$pid" munged || die "munged started but its pidfile /run/munge/munged.pid is not usable"
    echo "$pid" >"$STATE/pids/munged.pid"
    say "started munged, PID $pid"
}

# ---------------------------------------------------------------- slurm.conf
write_conf() {
    local host cpus boards sockets cores threads mem real
    host=$(hostname -s)
    local c
    c=$(slurmd -C | head -1)
    field() { sed -n "s/.*\b$1=\([^ ]*\).*/\1/p" <<<"$c"; }
    cpus=$(field CPUs); boards=$(field Boards); sockets=$(field SocketsPerBoard)
    cores=$(field CoresPerSocket); threads=$(field ThreadsPerCore); mem=$(field RealMemory)
    [[ -n $cpus && -n $mem ]] || die "could not read the node layout from 'slurmd -C': $c"
    real=$(( mem > 2048 ? mem - 1024 : mem / 2 ))   # overstating memory drains the node

    if [[ -e $CONF ]] && ! grep -qF "$MARK" "$CONF"; then
        local bak="$CONF.before-granjump.$(date +%Y%m%dT%H%M%S)"
        cp -p "$CONF" "$bak"
        say "backed up a slurm.conf this script did not write to $bak"
    fi
    install -d -m 0755 /etc/slurm
    cat >"$CONF.tmp" <<EOF
$MARK
# single node on localhost, no accounting database, no cgroups (limits not enforced)
ClusterName=localci
SlurmctldHost=$host(127.0.0.1)
SlurmUser=slurm
SlurmdUser=root
AuthType=auth/munge
CryptoType=crypto/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/backfill
ReturnToService=2
# finished jobs stay visible to 'squeue --states=all' for 15 min: Snakemake's squeue status
# needs MinJobAge >= 3 x slurm-init-seconds-before-status-checks
MinJobAge=900
SlurmctldPort=6817
SlurmdPort=6818
StateSaveLocation=$STATE/spool/slurmctld
SlurmdSpoolDir=$STATE/spool/slurmd
SlurmctldPidFile=$STATE/run/slurmctld.pid
SlurmdPidFile=$STATE/run/slurmd.pid
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
SlurmctldTimeout=30
SlurmdTimeout=60
InactiveLimit=0
KillWait=5
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus Boards=$boards SocketsPerBoard=$sockets CoresPerSocket=$cores ThreadsPerCore=$threads RealMemory=$real State=UNKNOWN
PartitionName=$PARTITION Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
    mv "$CONF.tmp" "$CONF"
    chmod 0644 "$CONF"
    say "wrote $CONF (node $host: $cpus CPUs, RealMemory=$real MB, partition $PARTITION)"
}

# ---------------------------------------------------------------- slurm daemons
node_state() { timeout 10 sinfo -h -N -o %T 2>/dev/null | head -1; }
node_idle() { [[ $(node_state) == idle* ]]; }
ctld_up() { timeout 5 scontrol ping 2>/dev/null | grep -q 'is UP'; }

start_daemon() {  # start_daemon NAME ARGS...
    local name=$1; shift
    local mine pid
    mine=$(recorded_pid "$name")
    if alive_as "$mine" "$name"; then
        say "$name already runs (ours, PID $mine)"
        return 0
    fi
    if running_any "$name"; then
        say "a $name runs that this script did not start; using it, will not stop it"
        return 0
    fi
    rm -f "$STATE/run/$name.pid"
    "$name" "$@"
    wait_for 15 "$name wrote its pidfile" test -s "$STATE/run/$name.pid" \
        || die "$name did not start within 15 s; see $STATE/log/$name.log"
    pid=$(cat "$STATE/run/$name.pid")
    alive_as "$pid" "$name" || die "$name exited right after starting; see $STATE/log/$name.log"
    echo "$pid" >"$STATE/pids/$name.pid"
    say "started $name, PID $pid"
}

cmd_start() {
    need_root
    install_packages
    install -d -m 0755 "$STATE" "$STATE/pids" "$STATE/spool"
    install -d -o slurm -g slurm -m 0755 "$STATE/run" "$STATE/log" "$STATE/spool/slurmctld"
    install -d -m 0755 "$STATE/spool/slurmd"
    start_munge
    # rewrite the config only while no slurm daemon runs (reconfigure cannot change it all)
    if running_any slurmctld || running_any slurmd; then
        grep -qF "$MARK" "$CONF" 2>/dev/null \
            || die "slurm daemons run with a configuration this script did not write"
    else
        write_conf
    fi
    # -c: start from a clean job state (no jobs left over from an earlier, killed run)
    start_daemon slurmctld -c
    wait_for 20 "slurmctld answers" ctld_up || die "slurmctld not UP within 20 s; see $STATE/log/slurmctld.log"
    start_daemon slurmd
    if ! wait_for 30 "node is idle" node_idle; then
        say "node is '$(node_state)', resuming it"
        timeout 10 scontrol update nodename="$(hostname -s)" state=resume || true
        wait_for 20 "node is idle" node_idle \
            || die "node stays '$(node_state)'; see $STATE/log/slurmd.log and $STATE/log/slurmctld.log"
    fi
    # smoke tests: an interactive step and a batch job, each bounded
    local out
    out=$(timeout 60 srun -t 1 -n 1 hostname) || die "smoke test 'srun hostname' failed"
    [[ $out == "$(hostname)" || $out == "$(hostname -s)" ]] || die "srun hostname printed '$out'"
    timeout 90 sbatch --wait -t 1 -n 1 -o /dev/null --wrap true >/dev/null \
        || die "smoke test 'sbatch --wait --wrap true' failed"
    say "ready: 'srun hostname' and 'sbatch --wait' work; partition $PARTITION; state in $STATE"
}

stop_one() {  # stop_one NAME [PIDFILE-THE-DAEMON-WRITES]
    local name=$1 dpid=${2:-}
    local pid
    pid=$(recorded_pid "$name")
    if [[ -z $pid ]]; then
        return 0
    fi
    if alive_as "$pid" "$name"; then
        kill -TERM "$pid" 2>/dev/null || true
        local t0=$SECONDS
        while alive_as "$pid" "$name" && (( SECONDS - t0 < 10 )); do sleep 0.5; done
        if alive_as "$pid" "$name"; then
            say "$name (PID $pid) ignored SIGTERM for 10 s; SIGKILL"
            kill -KILL "$pid" 2>/dev/null || true
            sleep 0.5
        fi
        say "stopped $name (PID $pid)"
    else
        say "$name (recorded PID $pid) is not running any more"
    fi
    rm -f "$STATE/pids/$name.pid"
    # a stale daemon pidfile breaks later starts and Debian's prerm scripts
    if [[ -n $dpid && -e $dpid ]] && ! alive_as "$(cat "$dpid" 2>/dev/null)" "$name"; then
        rm -f "$dpid"
    fi
}

cmd_stop() {
    need_root
    if [[ ! -d $STATE/pids ]] || [[ -z $(ls -A "$STATE/pids" 2>/dev/null) ]]; then
        say "nothing recorded in $STATE/pids: no daemon of ours to stop"
        return 0
    fi
    # our controller: cancel what is left in our cluster so no job step outlives it
    if alive_as "$(recorded_pid slurmctld)" slurmctld; then
        timeout 10 scancel --user="$(id -un)" 2>/dev/null || true
        local t0=$SECONDS
        while [[ -n $(timeout 5 squeue -h -t running,completing -o %i 2>/dev/null) ]] \
              && (( SECONDS - t0 < 15 )); do sleep 1; done
    fi
    stop_one slurmd "$STATE/run/slurmd.pid"
    stop_one slurmctld "$STATE/run/slurmctld.pid"
    stop_one munged /run/munge/munged.pid
}

cmd_status() {
    local n pid
    for n in munged slurmctld slurmd; do
        pid=$(recorded_pid "$n")
        if alive_as "$pid" "$n"; then
            say "$n: runs, ours (PID $pid)"
        elif running_any "$n"; then
            say "$n: runs, not started by this script"
        else
            say "$n: not running"
        fi
    done
    if ctld_up; then timeout 10 sinfo || true; fi
}

case ${1:-} in
    start) cmd_start ;;
    stop) cmd_stop ;;
    status) cmd_status ;;
    *) echo "usage: $0 start|stop|status" >&2; exit 2 ;;
esac
