#!/usr/bin/env bash
# A one-node Slurm cluster on localhost for tests/slurm.rs: `start` installs Debian's slurm-wlm
# and munge if missing, makes a munge key, and starts munged, slurmctld and slurmd with their
# config, spool, state and logs in $TUMBLEWEED_SLURM_DIR (default /tmp/tumbleweed-slurm, where
# the test finds slurm.conf); `stop` stops them and removes the directory.
set -euo pipefail
DIR="${TUMBLEWEED_SLURM_DIR:-/tmp/tumbleweed-slurm}"

start() {
  if ! command -v sbatch >/dev/null || ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y --no-install-recommends slurm-wlm munge >/dev/null
  fi
  mkdir -p "$DIR"/{state,spool,log,munge}
  # munge: a key, and the daemon with its socket, pid and log in our directory.
  if [ ! -s /etc/munge/munge.key ]; then
    mungekey -c -k /etc/munge/munge.key
  fi
  chown munge:munge /etc/munge/munge.key "$DIR/munge"
  chmod 600 /etc/munge/munge.key
  mkdir -p /run/munge && chown munge:munge /run/munge
  if ! pgrep -x munged >/dev/null; then
    runuser -u munge -- munged --pid-file="$DIR/munge/munged.pid" --log-file="$DIR/munge/munged.log"
  fi
  cat >"$DIR/slurm.conf" <<CONF
ClusterName=tumbleweed
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
MaxArraySize=1001
NodeName=localhost CPUs=2 State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF="$DIR/slurm.conf"
  slurmctld -f "$SLURM_CONF"
  slurmd -f "$SLURM_CONF"
  # Ready when the node is idle (bounded wait).
  for _ in $(seq 1 60); do
    if sinfo -h -o '%t' 2>/dev/null | grep -qx 'idle'; then
      echo "slurm: localhost idle (SLURM_CONF=$SLURM_CONF)"
      return 0
    fi
    sleep 1
  done
  echo "slurm did not come up; logs in $DIR/log" >&2
  tail -n 20 "$DIR"/log/*.log >&2 || true
  return 1
}

stop_pid() {
  local file="$1"
  if [ -s "$file" ]; then
    kill "$(cat "$file")" 2>/dev/null || true
  fi
}

stop() {
  stop_pid "$DIR/slurmd.pid"
  stop_pid "$DIR/slurmctld.pid"
  stop_pid "$DIR/munge/munged.pid"
  sleep 1
  rm -rf "$DIR"
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  *) echo "usage: $0 start|stop" >&2; exit 2 ;;
esac
