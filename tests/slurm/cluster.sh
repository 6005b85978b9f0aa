#!/usr/bin/env bash
# A throw-away single-node SLURM cluster (slurmctld + slurmd + munged, no slurmdbd) for the
# slurm tests and for trying the SLURM profile on one machine.
#
#   tests/slurm/cluster.sh start DIR   # write DIR/etc/slurm.conf, start the daemons, wait for the node
#   . DIR/env                          # SLURM_CONF for sbatch/squeue/scancel/sinfo
#   tests/slurm/cluster.sh stop DIR    # cancel the jobs, stop the daemons that start launched
#
# Everything (config, munge key and socket, state, spool, pid files, daemon logs, the job
# completion records DIR/log/jobcomp.txt) lives in DIR. The node is sized from nproc and
# /proc/meminfo; select/cons_tres schedules cores and memory. Accounting is off
# (accounting_storage/none), so sacct has nothing to report: job status comes from squeue
# (MinJobAge keeps finished jobs visible for 5 minutes) and every finished job leaves a line in
# jobcomp.txt. Memory limits are enforced by jobacct_gather/linux polling every second
# (OverMemoryKill), not cgroups, so the cluster needs no cgroup setup and leaves none behind.
# Needs root (slurmd launches jobs) and the Debian packages slurm-wlm and munge.
set -euo pipefail

usage() {
  echo "usage: $0 start|stop DIR" >&2
  exit 2
}
[ $# -eq 2 ] || usage
ACTION=$1
DIR=$(mkdir -p "$2" && cd "$2" && pwd)
CONF="$DIR/etc/slurm.conf"

free_port() {
  python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

stop_pidfile() {
  # Stop the daemon whose pid file start wrote, and wait for it to exit.
  local pidfile=$1 pid
  [ -s "$pidfile" ] || return 0
  pid=$(cat "$pidfile")
  if kill -0 "$pid" 2>/dev/null; then
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.2
    done
    kill -0 "$pid" 2>/dev/null && kill -9 "$pid" 2>/dev/null || true
  fi
  rm -f "$pidfile"
}

start() {
  for cmd in munged slurmctld slurmd sbatch squeue; do
    command -v "$cmd" >/dev/null || { echo "$0: $cmd not found (apt-get install slurm-wlm munge)" >&2; exit 1; }
  done
  [ "$(id -u)" -eq 0 ] || { echo "$0: must run as root (slurmd launches the jobs)" >&2; exit 1; }
  [ ! -e "$CONF" ] || { echo "$0: $CONF exists; stop that cluster or use a fresh DIR" >&2; exit 1; }
  mkdir -p "$DIR"/{etc,state,spool,log,run}
  chmod 700 "$DIR" "$DIR/run"

  # munge: a fresh key and a private socket, so the system's munged (if any) is untouched.
  dd if=/dev/urandom of="$DIR/etc/munge.key" bs=1024 count=1 status=none
  chmod 400 "$DIR/etc/munge.key"
  munged --force --socket="$DIR/run/munge.socket" --key-file="$DIR/etc/munge.key" \
    --pid-file="$DIR/run/munged.pid" --log-file="$DIR/log/munged.log" \
    --seed-file="$DIR/state/munged.seed" 2>>"$DIR/log/munged.log"

  local node cpus mem_mb ctld_port slurmd_port
  node=$(hostname -s)
  cpus=$(nproc)
  mem_mb=$(awk '/^MemTotal:/ {print int($2 / 1024)}' /proc/meminfo)
  ctld_port=${SHEARED_SLURMCTLD_PORT:-$(free_port)}
  slurmd_port=${SHEARED_SLURMD_PORT:-$(free_port)}
  cat >"$CONF" <<CONF
# Written by tests/slurm/cluster.sh: one node, no accounting database.
ClusterName=sheared-test
SlurmctldHost=$node(127.0.0.1)
SlurmUser=root
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$DIR/run/munge.socket
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool/slurmd-%n
SlurmctldPidFile=$DIR/run/slurmctld.pid
SlurmdPidFile=$DIR/run/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$DIR/log/jobcomp.txt
JobAcctGatherType=jobacct_gather/linux
JobAcctGatherFrequency=task=1
JobAcctGatherParams=OverMemoryKill
# squeue is the status source without accounting: keep finished jobs listed for 5 minutes.
MinJobAge=300
KillWait=5
InactiveLimit=0
ReturnToService=2
SlurmdParameters=config_overrides
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=debug Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
  # The executor's job step (snakemake-executor-plugin-slurm-jobstep) strips every SLURM_*
  # variable, SLURM_CONF included, before it calls srun inside the job; on a real cluster srun
  # then finds /etc/slurm/slurm.conf, here it would find nothing. This srun, first on the PATH
  # that sbatch --export=ALL hands to the job, puts SLURM_CONF back.
  mkdir -p "$DIR/bin"
  printf '#!/bin/sh\nSLURM_CONF=%s exec %s "$@"\n' "$CONF" "$(command -v srun)" >"$DIR/bin/srun"
  chmod 755 "$DIR/bin/srun"
  printf 'export SLURM_CONF=%s\nexport PATH=%s/bin:$PATH\n' "$CONF" "$DIR" >"$DIR/env"

  export SLURM_CONF="$CONF"
  slurmctld -f "$CONF"
  slurmd -f "$CONF" -N "$node"
  for _ in $(seq 60); do
    case "$(sinfo -h -n "$node" -o %T 2>/dev/null)" in
      idle*) echo "slurm cluster up: node $node, $cpus CPUs, $mem_mb MB, SLURM_CONF=$CONF"; return 0 ;;
    esac
    sleep 0.5
  done
  echo "$0: node $node did not become idle; logs in $DIR/log" >&2
  sinfo -N -l >&2 || true
  tail -n 20 "$DIR"/log/*.log >&2 || true
  stop
  exit 1
}

stop() {
  export SLURM_CONF="$CONF"
  if [ -s "$DIR/run/slurmctld.pid" ] && command -v squeue >/dev/null; then
    local jobs
    jobs=$(squeue -h -o %i 2>/dev/null || true)
    if [ -n "$jobs" ]; then
      # shellcheck disable=SC2086
      scancel $jobs 2>/dev/null || true
      for _ in $(seq 50); do
        [ -z "$(squeue -h -t running,completing,pending -o %i 2>/dev/null)" ] && break
        sleep 0.2
      done
    fi
  fi
  stop_pidfile "$DIR/run/slurmd.pid"
  stop_pidfile "$DIR/run/slurmctld.pid"
  stop_pidfile "$DIR/run/munged.pid"
}

case "$ACTION" in
  start) start ;;
  stop) stop ;;
  *) usage ;;
esac
