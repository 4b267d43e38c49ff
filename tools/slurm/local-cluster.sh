#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, all of its state in one folder: munged, slurmctld and
# slurmd started as root from a configuration written there, on free ports, so it meets no system
# daemon. For the cluster test (tests/slurm_cluster_test.sh) and for trying the farm scripts
# (docs/farm.md) on a machine without a cluster. Needs Debian's slurm-wlm and munge
# (tools/install-deps.sh installs them).
#
#   tools/slurm/local-cluster.sh start DIR   start it; prints the SLURM_CONF line to export
#   tools/slurm/local-cluster.sh stop DIR    stop every daemon started there (by their pid files)
set -euo pipefail

usage() { echo "usage: $0 start|stop DIR" >&2; exit 2; }
[ $# -eq 2 ] || usage
action=$1
dir=$(realpath -m "$2")

free_port() {
  python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

stop() {
  for daemon in slurmd slurmctld munged; do
    local pidfile="$dir/$daemon.pid"
    [ -f "$pidfile" ] || continue
    local pid
    pid=$(cat "$pidfile")
    if kill -0 "$pid" 2>/dev/null; then
      kill "$pid" 2>/dev/null || true
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2>/dev/null || true
    fi
    rm -f "$pidfile"
  done
}

# Waits up to $1 seconds for the command after it to succeed.
wait_for() {
  local seconds=$1
  shift
  for _ in $(seq $((seconds * 10))); do
    "$@" >/dev/null 2>&1 && return 0
    sleep 0.1
  done
  return 1
}

start() {
  for tool in munged mungekey slurmctld slurmd sinfo; do
    command -v "$tool" >/dev/null || { echo "local-cluster: $tool is not installed (tools/install-deps.sh installs slurm-wlm and munge)" >&2; exit 1; }
  done
  [ "$(id -u)" -eq 0 ] || { echo "local-cluster: slurmd must run as root" >&2; exit 1; }
  mkdir -p "$dir/state" "$dir/spool" "$dir/munge"
  chmod 700 "$dir/munge"
  [ -f "$dir/munge/munge.key" ] || mungekey --create --keyfile="$dir/munge/munge.key"
  # --force: the folder may sit under /tmp, which munged finds too open for its socket.
  munged --force --key-file="$dir/munge/munge.key" --socket="$dir/munge/socket" --pid-file="$dir/munged.pid" \
    --log-file="$dir/munged.log" --seed-file="$dir/munge/seed"
  wait_for 10 munge -S "$dir/munge/socket" -n || { echo "local-cluster: munged did not start ($dir/munged.log)" >&2; exit 1; }

  local host
  host=$(hostname -s)
  cat > "$dir/slurm.conf" <<EOF
ClusterName=manylight
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
AuthType=auth/munge
AuthInfo=socket=$dir/munge/socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
# No cgroups, accounting or MPI: a container or a bare test machine has none set up.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
InactiveLimit=0
# Finished jobs stay visible to scontrol for 10 minutes (no accounting database to ask).
MinJobAge=600
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=local Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF="$dir/slurm.conf"
  slurmctld -i
  slurmd
  if ! wait_for 30 bash -c "sinfo -h -o %t | grep -qx idle"; then
    echo "local-cluster: the node did not come up ($dir/slurmctld.log, $dir/slurmd.log)" >&2
    stop
    exit 1
  fi
  echo "export SLURM_CONF=$dir/slurm.conf"
}

case $action in
  start) start ;;
  stop) stop ;;
  *) usage ;;
esac
