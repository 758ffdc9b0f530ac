#!/bin/bash
# A private single-node Slurm cluster (munged, slurmctld, slurmd) for tests and trials, run as root
# without systemd. Everything lives in one state directory: the slurm.conf, a private MUNGE key and
# socket, the controller's state, the node's spool, pid and log files. Two clusters (two CI jobs on
# one machine) coexist: each has its own directory, MUNGE socket and loopback ports, picked free at
# start. Nothing outside the directory is read or written, except /usr/bin and /usr/sbin binaries.
#
#   tools/slurm/private_cluster.sh start DIR   # DIR must not exist or be empty; waits until idle
#   . DIR/env.sh                               # exports SLURM_CONF for sbatch/squeue/sinfo/scancel
#   tools/slurm/private_cluster.sh stop DIR    # cancels jobs, stops every daemon by its pid file
#   tools/slurm/private_cluster.sh logs DIR    # prints the daemons' logs (for failure reports)
#
# Needs Debian's slurm-wlm and munge (tools/setup.sh installs both) and the `munge` user that the
# munge package creates. The cluster has one partition `debug` with the node `hostname -s`,
# CPUs = nproc, jobs run as root.
set -euo pipefail

die() { echo "private_cluster: $*" >&2; exit 1; }

need_tools() {
  local t missing=()
  for t in munged slurmctld slurmd sinfo sbatch scancel runuser; do
    command -v "$t" >/dev/null 2>&1 || missing+=("$t")
  done
  [ ${#missing[@]} -eq 0 ] || die "missing ${missing[*]} (install slurm-wlm and munge: tools/setup.sh)"
  id munge >/dev/null 2>&1 || die "no user 'munge' (the munge package creates it: tools/setup.sh)"
  [ "$(id -u)" -eq 0 ] || die "must run as root (slurmd launches jobs as their owner)"
}

# Two distinct free TCP ports on the loopback interface (bound once, released, then used by the
# daemons; a port taken in between makes the daemon fail to start, which start reports).
free_ports() {
  python3 - <<'EOF'
import socket
socks = []
for _ in range(2):
    s = socket.socket(); s.bind(("127.0.0.1", 0)); socks.append(s)
print(" ".join(str(s.getsockname()[1]) for s in socks))
for s in socks: s.close()
EOF
}

write_conf() {
  local dir=$1 host=$2 ctld_port=$3 slurmd_port=$4
  cat >"$dir/slurm.conf" <<EOF
# Written by tools/slurm/private_cluster.sh for a private single-node cluster.
ClusterName=private
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
SlurmdParameters=config_overrides
MailProg=/bin/true
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
MinJobAge=300
KillWait=5
Waittime=0
NodeName=$host NodeAddr=127.0.0.1 NodeHostname=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  printf 'export SLURM_CONF=%q\n' "$dir/slurm.conf" >"$dir/env.sh"
}

# munged as user munge, with a private key, socket, pid, log and seed file in DIR/munge.
start_munge() {
  local dir=$1 m=$1/munge
  mkdir -p "$m"
  head -c 1024 /dev/urandom >"$m/munge.key"
  chown -R munge: "$m"
  chmod 755 "$m" # munged requires the socket directory to be searchable by all
  chmod 400 "$m/munge.key"
  runuser -u munge -- munged --socket="$m/munge.socket" --key-file="$m/munge.key" \
    --pid-file="$m/munged.pid" --log-file="$m/munged.log" --seed-file="$m/munged.seed" ||
    { cat "$m/munged.log" >&2 2>/dev/null || true; die "munged failed to start"; }
  wait_for "munged socket" 10 test -S "$m/munge.socket"
}

# wait_for WHAT SECONDS CMD...: poll CMD every 0.2 s until it succeeds or SECONDS pass.
wait_for() {
  local what=$1 seconds=$2 i
  shift 2
  for ((i = 0; i < seconds * 5; i++)); do
    "$@" >/dev/null 2>&1 && return 0
    sleep 0.2
  done
  echo "private_cluster: timed out after ${seconds} s waiting for $what" >&2
  return 1
}

node_idle() { [ "$(sinfo -h -N -o %t 2>/dev/null)" = "idle" ]; }

cmd_start() {
  local dir=$1 host ports
  need_tools
  [ ! -e "$dir" ] || [ -z "$(ls -A "$dir")" ] || die "$dir exists and is not empty"
  mkdir -p "$dir"
  dir=$(cd "$dir" && pwd)
  chmod 755 "$dir" # the munge user must traverse it to its own subdirectory
  runuser -u munge -- test -x "$dir" ||
    die "user munge cannot reach $dir (a parent directory is not searchable by others: chmod o+x it)"
  mkdir -p "$dir/state" "$dir/spool" "$dir/run" "$dir/log"
  host=$(hostname -s)
  read -r -a ports <<<"$(free_ports)"
  write_conf "$dir" "$host" "${ports[0]}" "${ports[1]}"
  start_munge "$dir"
  export SLURM_CONF=$dir/slurm.conf
  slurmctld -f "$SLURM_CONF" || { cmd_logs "$dir"; die "slurmctld failed to start"; }
  slurmd -f "$SLURM_CONF" || { cmd_logs "$dir"; die "slurmd failed to start"; }
  if ! wait_for "node $host to be idle" 30 node_idle; then
    sinfo -N -l >&2 || true
    cmd_logs "$dir"
    die "the cluster in $dir did not come up (stop it with: $0 stop $dir)"
  fi
  echo "private_cluster: up in $dir (SLURM_CONF=$SLURM_CONF, ports ${ports[*]}, node $host, $(nproc) CPUs)"
}

# stop_pid NAME PIDFILE: TERM, up to 10 s grace, then KILL; only the process the file names.
stop_pid() {
  local name=$1 file=$2 pid i
  [ -s "$file" ] || return 0
  pid=$(cat "$file")
  kill -0 "$pid" 2>/dev/null || { rm -f "$file"; return 0; }
  kill -TERM "$pid" 2>/dev/null || true
  for ((i = 0; i < 50; i++)); do
    kill -0 "$pid" 2>/dev/null || { rm -f "$file"; return 0; }
    sleep 0.2
  done
  echo "private_cluster: $name (pid $pid) ignored TERM; killing it" >&2
  kill -KILL "$pid" 2>/dev/null || true
  rm -f "$file"
}

cmd_stop() {
  local dir=$1
  [ -d "$dir" ] || return 0
  dir=$(cd "$dir" && pwd)
  if [ -s "$dir/run/slurmctld.pid" ] && kill -0 "$(cat "$dir/run/slurmctld.pid")" 2>/dev/null; then
    SLURM_CONF=$dir/slurm.conf scancel --quiet --user=root 2>/dev/null || true
    SLURM_CONF=$dir/slurm.conf wait_for "jobs to end" 15 jobs_gone || true
  fi
  stop_pid slurmd "$dir/run/slurmd.pid"
  stop_pid slurmctld "$dir/run/slurmctld.pid"
  stop_pid munged "$dir/munge/munged.pid"
}

jobs_gone() { [ -z "$(squeue -h -o %i 2>/dev/null)" ]; }

cmd_logs() {
  local dir=$1 f
  for f in "$dir/log/slurmctld.log" "$dir/log/slurmd.log" "$dir/munge/munged.log"; do
    [ -f "$f" ] || continue
    echo "===== $f (last 60 lines) =====" >&2
    tail -n 60 "$f" >&2
  done
}

[ $# -eq 2 ] || die "usage: $0 start|stop|logs DIR"
case $1 in
  start) cmd_start "$2" ;;
  stop) cmd_stop "$2" ;;
  logs) cmd_logs "$2" ;;
  *) die "unknown command '$1' (start, stop or logs)" ;;
esac
