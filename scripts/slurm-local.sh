#!/usr/bin/env bash
# A real single-node Slurm cluster on this machine, for testing gaitfarm's
# Slurm chain (Debian's munge and Slurm packages; needs root).
#
#   scripts/slurm-local.sh start   install if needed, start munged,
#                                  slurmctld and slurmd; print SLURM_CONF
#   scripts/slurm-local.sh stop    stop the daemons this script started
#
# Everything lives in $GAITFARM_SLURM_DIR (default /tmp/gaitfarm-slurm),
# on its own ports ($GAITFARM_SLURM_PORT and the next, default 6917-6918),
# so it never clashes with a cluster already running here. Clients find it
# through SLURM_CONF: `export SLURM_CONF=$GAITFARM_SLURM_DIR/slurm.conf`.
set -euo pipefail

dir=${GAITFARM_SLURM_DIR:-/tmp/gaitfarm-slurm}
port=${GAITFARM_SLURM_PORT:-6917}
conf=$dir/slurm.conf
host=$(hostname -s)

log() { echo "slurm-local: $*" >&2; }

install() {
  if command -v slurmctld >/dev/null && command -v slurmd >/dev/null && command -v sbatch >/dev/null \
    && command -v munged >/dev/null; then
    return
  fi
  log "installing munge and Slurm from Debian's packages"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends munge slurmctld slurmd slurm-client >/dev/null
}

start_munge() {
  if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    return # a munged is already serving this machine
  fi
  mkdir -p /run/munge /var/log/munge /var/lib/munge
  chown munge:munge /run/munge /var/log/munge /var/lib/munge
  chmod 0755 /run/munge
  if [ ! -s /etc/munge/munge.key ]; then
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
  fi
  chown munge:munge /etc/munge/munge.key
  chmod 0400 /etc/munge/munge.key
  runuser -u munge -- /usr/sbin/munged
  for _ in $(seq 100); do
    if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
      # Ours to stop (munged writes its pid where it may, not in $dir).
      cp /run/munge/munged.pid "$dir/munged.pid"
      return
    fi
    sleep 0.1
  done
  log "munged did not start"
  exit 1
}

write_conf() {
  if ! getent hosts "$host" >/dev/null; then
    echo "127.0.0.1 $host" >>/etc/hosts
  fi
  local mem_mb
  mem_mb=$(awk '/MemTotal/ { printf "%d", $2 / 1024 * 0.9 }' /proc/meminfo)
  mkdir -p "$dir/state" "$dir/spool" "$dir/log"
  cat >"$conf" <<EOF
ClusterName=gaitfarm-test
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
AuthType=auth/munge
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
MailProg=/bin/true
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
SchedulerParameters=batch_sched_delay=0
ReturnToService=2
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=$mem_mb State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
}

wait_for() { # what, command...
  local what=$1
  shift
  for _ in $(seq 300); do
    if "$@"; then return; fi
    sleep 0.1
  done
  log "gave up waiting for $what; see $dir/log/"
  exit 1
}

node_idle() { [ "$(sinfo -h -n "$host" -o %T 2>/dev/null)" = idle ]; }
ctld_up() { scontrol ping 2>/dev/null | grep -q UP; }

start() {
  install
  mkdir -p "$dir"
  if [ -f "$dir/slurmctld.pid" ] && kill -0 "$(cat "$dir/slurmctld.pid")" 2>/dev/null; then
    log "already running ($conf)"
    echo "SLURM_CONF=$conf"
    return
  fi
  start_munge
  write_conf
  export SLURM_CONF=$conf
  slurmctld -i -f "$conf"
  wait_for slurmctld ctld_up
  slurmd -f "$conf"
  wait_for "the node to be idle" node_idle
  log "cluster up: export SLURM_CONF=$conf"
  echo "SLURM_CONF=$conf"
}

stop_pid() { # name, pid file
  local pid
  [ -f "$2" ] || return 0
  pid=$(cat "$2")
  if kill -0 "$pid" 2>/dev/null; then
    kill -TERM "$pid"
    for _ in $(seq 100); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.1
    done
    kill -0 "$pid" 2>/dev/null && { log "$1 ($pid) did not stop; killing it"; kill -KILL "$pid"; }
  fi
  rm -f "$2"
}

stop() {
  stop_pid slurmd "$dir/slurmd.pid"
  stop_pid slurmctld "$dir/slurmctld.pid"
  stop_pid munged "$dir/munged.pid"
  log "stopped"
}

case ${1:-} in
  start) start ;;
  stop) stop ;;
  *)
    echo "usage: $0 start|stop" >&2
    exit 2
    ;;
esac
