#!/usr/bin/env bash
# A one-node Slurm cluster on this machine (slurmctld + slurmd + munge on localhost): what
# the tests submit `undulate sweep --slurm` to, and how to try a sweep on a laptop.
#
#   sudo tools/slurm-local.sh          # install (Debian/Ubuntu: apt-get) and start; idempotent
#   sudo tools/slurm-local.sh stop     # stop slurmd, slurmctld (munged is left running)
#   tools/slurm-local.sh status        # sinfo
#
# Runs as root. It writes /etc/slurm/slurm.conf unless one is there that it did not write
# (a real cluster's: then it stops and says so). No cgroups (proctrack/linuxproc, task/none),
# no accounting database; one partition `debug` with every CPU and most of the memory.
set -euo pipefail

action=${1:-start}
state=${SLURM_LOCAL_STATE:-/var/lib/slurm-local}
conf=/etc/slurm/slurm.conf
marker="# written by undulate tools/slurm-local.sh"
node=$(hostname -s)

say() { echo "slurm-local: $*" >&2; }

install() {
    if command -v slurmctld >/dev/null && command -v slurmd >/dev/null &&
        command -v sbatch >/dev/null && command -v munged >/dev/null; then
        return
    fi
    say "installing slurm-wlm and munge with apt-get"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq slurm-wlm munge >/dev/null
}

write_conf() {
    if [[ -f $conf ]] && ! grep -qF "$marker" "$conf"; then
        say "$conf exists and was not written by this script; not touching it"
        exit 1
    fi
    local mem
    mem=$(awk '/MemTotal/ { printf "%d", $2 / 1024 * 0.8 }' /proc/meminfo)
    mkdir -p /etc/slurm "$state/ctld" "$state/d"
    cat >"$conf" <<EOF
$marker
ClusterName=local
SlurmctldHost=$node
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/d
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/slurmctld.log
SlurmdLogFile=$state/slurmd.log
SlurmctldTimeout=30
SlurmdTimeout=30
KillWait=10
NodeName=$node CPUs=$(nproc) RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
}

start_munge() {
    if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
        return
    fi
    [[ -f /etc/munge/munge.key ]] || {
        mkdir -p /etc/munge
        dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null
    }
    chown munge:munge /etc/munge/munge.key
    chmod 400 /etc/munge/munge.key
    mkdir -p /run/munge /var/log/munge /var/lib/munge
    chown munge:munge /run/munge /var/log/munge /var/lib/munge
    runuser -u munge -- /usr/sbin/munged
    for _ in $(seq 50); do
        munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && return
        sleep 0.1
    done
    say "munged did not come up"
    exit 1
}

running() { [[ -f $1 ]] && kill -0 "$(cat "$1")" 2>/dev/null; }

start() {
    install
    write_conf
    start_munge
    running "$state/slurmctld.pid" || slurmctld
    running "$state/slurmd.pid" || slurmd
    for _ in $(seq 60); do
        case $(sinfo -h -n "$node" -o %T 2>/dev/null) in
        idle* | mixed* | allocated*) say "node $node up: $(sinfo -h -o '%P %c CPUs %m MB')"; return ;;
        down* | drain*) scontrol update nodename="$node" state=resume 2>/dev/null || true ;;
        esac
        sleep 0.5
    done
    say "the node did not come up; see $state/slurmctld.log and $state/slurmd.log"
    exit 1
}

stop() {
    for d in slurmd slurmctld; do
        if running "$state/$d.pid"; then kill "$(cat "$state/$d.pid")"; fi
    done
}

case $action in
start) start ;;
stop) stop ;;
status) sinfo ;;
*)
    echo "usage: $0 [start|stop|status]" >&2
    exit 2
    ;;
esac
