#!/usr/bin/env bash
# A real single-node Slurm cluster on this machine, for tests and trying out scripts/slurm/
# (docs/cluster.md). Needs root and Debian 12's slurm-wlm + munge
# (GRASPCUE_WITH_SLURM=1 bash scripts/install-deps.sh). Nothing outside DIR is written or changed:
# the munge key, sockets, slurm.conf, state, spool, pid and log files all live in DIR, and no
# systemd unit is used.
#
#   scripts/slurm-local-cluster.sh start [DIR]   # prints: export SLURM_CONF=DIR/slurm.conf
#   scripts/slurm-local-cluster.sh stop  [DIR]   # stops the daemons by their pid files
#   scripts/slurm-local-cluster.sh status [DIR]
#
# DIR defaults to /tmp/graspcue-slurm. Client commands (sbatch, squeue, sinfo, scancel) find the
# cluster through SLURM_CONF. Ports: GRASPCUE_SLURMCTLD_PORT (6817) and GRASPCUE_SLURMD_PORT (6818).
set -euo pipefail

action=${1:-}
dir=${2:-/tmp/graspcue-slurm}
ctld_port=${GRASPCUE_SLURMCTLD_PORT:-6817}
slurmd_port=${GRASPCUE_SLURMD_PORT:-6818}

die() {
  echo "slurm-local-cluster: $*" >&2
  exit 1
}

# Sends TERM to the process in a pid file and waits (up to 20 s, then KILL) until it is gone.
stop_pidfile() {
  local name=$1 file=$2 pid
  [[ -s $file ]] || return 0
  pid=$(cat "$file")
  if [[ $pid =~ ^[0-9]+$ ]] && kill -0 "$pid" 2>/dev/null; then
    kill -TERM "$pid" 2>/dev/null || true
    for _ in $(seq 1 100); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.2
    done
    if kill -0 "$pid" 2>/dev/null; then
      echo "slurm-local-cluster: $name ($pid) ignored TERM; sending KILL" >&2
      kill -KILL "$pid" 2>/dev/null || true
    fi
  fi
  rm -f "$file"
}

# Waits until a pid file names a live process (the daemons write it after forking).
wait_pidfile() {
  local name=$1 file=$2 log=$3
  for _ in $(seq 1 100); do
    if [[ -s $file ]] && kill -0 "$(cat "$file")" 2>/dev/null; then return 0; fi
    sleep 0.1
  done
  echo "slurm-local-cluster: $name did not start; last lines of $log:" >&2
  tail -n 20 "$log" >&2 2>/dev/null || true
  return 1
}

do_stop() {
  [[ -d $dir ]] || return 0
  # Jobs first (their steps are children of slurmstepd, which slurmd does not kill on exit).
  if [[ -s $dir/slurmctld.pid ]] && kill -0 "$(cat "$dir/slurmctld.pid")" 2>/dev/null; then
    SLURM_CONF=$dir/slurm.conf timeout 10 scancel --quiet --user=root 2>/dev/null || true
  fi
  stop_pidfile slurmd "$dir/slurmd.pid"
  stop_pidfile slurmctld "$dir/slurmctld.pid"
  stop_pidfile munged "$dir/munge/munged.pid"
}

do_start() {
  [[ $(id -u) -eq 0 ]] || die "must run as root (the daemons run as root, munged as munge)"
  for tool in mungekey munged slurmctld slurmd sbatch sinfo; do
    command -v "$tool" >/dev/null ||
      die "$tool not found: install slurm-wlm and munge (GRASPCUE_WITH_SLURM=1 bash scripts/install-deps.sh)"
  done
  id munge >/dev/null 2>&1 || die "user munge does not exist (is the munge package installed?)"
  if [[ -s $dir/slurmctld.pid ]] && kill -0 "$(cat "$dir/slurmctld.pid")" 2>/dev/null; then
    die "a cluster is already running from $dir (stop it first: $0 stop $dir)"
  fi
  do_stop  # leftovers of a crashed earlier start
  rm -rf "$dir"
  mkdir -p "$dir"/{state,spool,munge}
  # munge checks that nobody but its owner can change the key or the socket folder.
  chmod 755 "$dir"
  chown munge:munge "$dir/munge"
  chmod 711 "$dir/munge"  # clients (root) must reach the socket; munged insists on o+x

  # munge: a fresh key for this cluster, owned by munge, readable only by it.
  runuser -u munge -- mungekey --create --keyfile="$dir/munge/munge.key"
  chown munge:munge "$dir/munge/munge.key"
  chmod 400 "$dir/munge/munge.key"
  runuser -u munge -- munged \
    --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket" \
    --pid-file="$dir/munge/munged.pid" --log-file="$dir/munge/munged.log" \
    --seed-file="$dir/munge/munged.seed" --num-threads=2
  wait_pidfile munged "$dir/munge/munged.pid" "$dir/munge/munged.log"

  local host cpus mem_free real_memory
  host=$(hostname -s)
  cpus=$(nproc)
  mem_free=$(free -m | awk '/^Mem:/ {print $4}')
  real_memory=$((mem_free * 9 / 10))
  ((real_memory >= 100)) || die "only ${mem_free} MB free memory"
  cat >"$dir/slurm.conf" <<EOF
# Written by scripts/slurm-local-cluster.sh: a one-node cluster for tests.
ClusterName=graspcue
SlurmctldHost=$host
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MinJobAge=600
SlurmdTimeout=60
NodeName=$host CPUs=$cpus RealMemory=$real_memory State=UNKNOWN
PartitionName=main Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  chmod 644 "$dir/slurm.conf"
  export SLURM_CONF=$dir/slurm.conf

  slurmctld -f "$SLURM_CONF"
  wait_pidfile slurmctld "$dir/slurmctld.pid" "$dir/slurmctld.log"
  slurmd -f "$SLURM_CONF"
  wait_pidfile slurmd "$dir/slurmd.pid" "$dir/slurmd.log"

  # Ready when the node accepts work.
  local state=""
  for _ in $(seq 1 150); do
    state=$(sinfo -h -N -o '%T' 2>/dev/null | head -n 1 || true)
    if [[ $state == idle* || $state == mixed* ]]; then
      echo "slurm-local-cluster: node $host ($cpus CPUs, ${real_memory} MB) is $state" >&2
      echo "export SLURM_CONF=$SLURM_CONF"
      return 0
    fi
    sleep 0.2
  done
  echo "slurm-local-cluster: node did not become idle (state '$state'); logs in $dir" >&2
  tail -n 20 "$dir/slurmctld.log" "$dir/slurmd.log" >&2 || true
  do_stop
  exit 1
}

do_status() {
  [[ -f $dir/slurm.conf ]] || die "no cluster in $dir"
  for f in munge/munged.pid slurmctld.pid slurmd.pid; do
    if [[ -s $dir/$f ]] && kill -0 "$(cat "$dir/$f")" 2>/dev/null; then
      echo "$(basename "$f" .pid): running ($(cat "$dir/$f"))"
    else
      echo "$(basename "$f" .pid): not running"
    fi
  done
  SLURM_CONF=$dir/slurm.conf sinfo -N 2>/dev/null || true
}

case $action in
  start) do_start ;;
  stop)
    [[ $(id -u) -eq 0 ]] || die "must run as root"
    do_stop
    ;;
  status) do_status ;;
  *) die "usage: $0 start|stop|status [DIR]" ;;
esac
