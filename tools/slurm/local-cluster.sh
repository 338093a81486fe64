#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, for testing fuji's farm scripts against the real
# scheduler: munge for authentication, one slurmctld and one slurmd, one default partition.
#
#   tools/slurm/local-cluster.sh start [DIR]   install what is missing (Debian), start, wait
#   tools/slurm/local-cluster.sh stop  [DIR]   stop what start started
#   tools/slurm/local-cluster.sh env   [DIR]   print the export line that points clients at it
#
# DIR (default target/slurm) holds the configuration, state, spool, logs and pid files. The
# configuration stays there: clients find it through SLURM_CONF, which `env` prints, so nothing
# in /etc/slurm is written. Needs root (or sudo), as slurmd does.
set -euo pipefail

cmd=${1:-}
dir=${2:-target/slurm}
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
conf="$dir/slurm.conf"

sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"

started_munge="$dir/started-munged"

install() {
  if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null ||
    ! command -v munged >/dev/null || ! command -v sbatch >/dev/null; then
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends \
      slurm-wlm munge
  fi
}

start_munge() {
  if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    return
  fi
  if [ ! -s /etc/munge/munge.key ]; then
    $sudo dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
    $sudo chown munge:munge /etc/munge/munge.key
    $sudo chmod 400 /etc/munge/munge.key
  fi
  $sudo mkdir -p /run/munge
  $sudo chown munge:munge /run/munge
  $sudo runuser -u munge -- /usr/sbin/munged
  touch "$started_munge"
  for _ in $(seq 50); do
    if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
      return
    fi
    sleep 0.1
  done
  echo "local-cluster: munged did not start" >&2
  exit 1
}

write_conf() {
  local host node
  host=$(hostname -s)
  # The node line as slurmd measures this machine, so the node is never drained for claiming
  # more than it has.
  node=$(slurmd -C | head -n 1)
  mkdir -p "$dir/state" "$dir/spool" "$dir/logs"
  cat >"$conf" <<EOF
ClusterName=fuji-local
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/logs/slurmctld.log
SlurmdLogFile=$dir/logs/slurmd.log
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
$node State=UNKNOWN
PartitionName=local Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
}

running() {
  local pidfile=$1
  [ -s "$pidfile" ] && kill -0 "$(cat "$pidfile")" 2>/dev/null
}

start() {
  install
  start_munge
  write_conf
  export SLURM_CONF="$conf"
  running "$dir/slurmctld.pid" || $sudo slurmctld -f "$conf"
  running "$dir/slurmd.pid" || $sudo slurmd -f "$conf"
  for _ in $(seq 100); do
    state=$(sinfo -h -o '%T' 2>/dev/null | head -n 1 || true)
    case "$state" in
    idle | mixed | allocated)
      echo "local-cluster: up ($(sinfo -h -o '%P %D node(s) %c CPUs %T' | head -n 1)); export SLURM_CONF=$conf"
      return
      ;;
    esac
    sleep 0.2
  done
  echo "local-cluster: the node did not come up (state: ${state:-none}); see $dir/logs" >&2
  exit 1
}

stop() {
  local pids=()
  for daemon in slurmd slurmctld; do
    if running "$dir/$daemon.pid"; then
      pids+=("$(cat "$dir/$daemon.pid")")
    fi
  done
  if [ -e "$started_munge" ] && [ -s /run/munge/munged.pid ]; then
    pids+=("$(cat /run/munge/munged.pid)")
  fi
  rm -f "$started_munge"
  for pid in "${pids[@]}"; do
    $sudo kill "$pid" 2>/dev/null || true
  done
  # Wait for each to exit (slurmctld saves its state first), so a following start finds the
  # ports free.
  for pid in "${pids[@]}"; do
    for _ in $(seq 100); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.1
    done
  done
  echo "local-cluster: stopped"
}

case "$cmd" in
start) start ;;
stop) stop ;;
env) echo "export SLURM_CONF=$conf" ;;
*)
  echo "usage: $0 start|stop|env [DIR]" >&2
  exit 2
  ;;
esac
