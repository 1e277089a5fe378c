#!/usr/bin/env bash
# A private single-node Slurm cluster (controller and compute daemon on localhost), for the Slurm
# backend's integration test and for trying the backend on one machine:
#
#   deploy/slurm/private-cluster.sh start DIR   # prints one line, SLURM_CONF=DIR/slurm.conf
#   deploy/slurm/private-cluster.sh stop DIR
#
#   e.g. export $(deploy/slurm/private-cluster.sh start /tmp/slurm); sbatch ...; squeue
#
# For Debian 12's slurm-wlm 22.05 with munge (deploy/setup.sh installs both), run as root.
# Everything of the cluster lives in DIR (slurm.conf, state/, spool/, the pid files, log/);
# its two ports are free ones picked at each start (16817 upward), so two clusters, or a system
# Slurm, do not clash. start reuses a cluster of DIR that is already up; otherwise it starts afresh
# (the controller's state is cleared: no old jobs, job ids go on) and waits until the node is
# idle (60 s at most; on failure it prints the logs' last lines, stops what it started, exits 1).
# start starts munged when none answers; stop never stops munged. stop cancels the cluster's jobs,
# stops both daemons and kills what is left of its jobs; stopping a stopped cluster does nothing.
# There is no accounting database (sacct has nothing): jobs are seen with squeue and
# scontrol show job until MinJobAge (Slurm's default, 300 s) after they end.
set -euo pipefail

log() { echo "private-cluster: $*" >&2; }
die() { log "$*"; exit 1; }

usage() { die "usage: $0 start|stop DIR"; }
[ $# -eq 2 ] || usage
action=$1
case $action in start|stop) ;; *) usage ;; esac
[ -n "$2" ] || usage
if [ "$action" = start ]; then
  mkdir -p "$2"
elif [ ! -d "$2" ]; then
  exit 0   # nothing was ever started there
fi
DIR=$(cd "$2" && pwd -P)
CONF=$DIR/slurm.conf
LOG=$DIR/log
PORT_LOCK=${TMPDIR:-/tmp}/talus-private-slurm.lock

# The NUL-separated /proc/PID/FILE ($1, $2) into the array named $3, without a fork (the
# scans of /proc below read every process; forks are slow in some sandboxes).
read_proc() { mapfile -t -d '' "$3" 2>/dev/null < "/proc/$1/$2"; }

# Whether process $1 is the daemon $2 (slurmctld or slurmd) of this cluster.
is_daemon() {
  local -a argv
  local a base
  read_proc "$1" cmdline argv || return 1
  [ ${#argv[@]} -gt 1 ] || return 1
  base=${argv[0]##*/}
  [[ "$base" == "$2" || "$base" == "$2-wlm" ]] || return 1
  for a in "${argv[@]:1}"; do
    [ "$a" = "$CONF" ] && return 0
  done
  return 1
}

# The pid of this cluster's daemon $1 (from its pid file), or nothing.
daemon_pid() {
  local pid=
  read -r pid 2>/dev/null < "$DIR/$1.pid" || true
  if [[ "$pid" =~ ^[0-9]+$ ]] && is_daemon "$pid" "$1"; then echo "$pid"; fi
  return 0
}

# The processes of this cluster, as "pid comm" lines: those with this SLURM_CONF in their
# environment that are its daemons (started with it), slurmstepd (started by its slurmd) or the
# jobs' processes (SLURM_JOB_ID set; found even when their slurmstepd died). This script and its
# callers (which may have the same SLURM_CONF) are never among them.
cluster_procs() {
  local -a env f
  local self=" " pid=$$ line p comm joined IFS=$' \t\n'
  while [ "$pid" -gt 1 ] 2>/dev/null; do
    self+="$pid "
    read -r line 2>/dev/null < "/proc/$pid/stat" || break
    read -r -a f <<< "${line##*) }"
    pid=${f[1]}
  done
  IFS=$'\n'
  for p in /proc/[0-9]*; do
    p=${p#/proc/}
    [[ "$self" == *" $p "* ]] && continue
    read -r comm 2>/dev/null < "/proc/$p/comm" || continue
    read_proc "$p" environ env || continue
    joined=$'\n'"${env[*]}"$'\n'
    [[ "$joined" == *$'\n'"SLURM_CONF=$CONF"$'\n'* ]] || continue
    case $comm in
      slurmctld*|slurmd|slurmd-wlm|slurmscriptd|slurmstepd*) echo "$p $comm" ;;
      *) [[ "$joined" == *$'\n'SLURM_JOB_ID=* ]] && echo "$p $comm" ;;
    esac
  done
  return 0
}

# The pids of cluster_procs, or of its slurmstepd only with $1 = steps.
cluster_pids() {
  local p comm
  while read -r p comm; do
    [ "${1:-}" != steps ] || [[ "$comm" == slurmstepd* ]] || continue
    echo "$p"
  done < <(cluster_procs)
}

alive() {
  local key state
  while read -r key state; do
    [ "$key" = State: ] && { [ "$state" != Z ] && [[ "$state" != Z\ * ]]; return; }
  done 2>/dev/null < "/proc/$1/status"
  return 1
}

# TERM, up to 10 s for it to end, then KILL.
stop_pid() {
  local pid=$1 name=$2
  kill -TERM "$pid" 2>/dev/null || return 0
  for _ in $(seq 50); do
    alive "$pid" || { log "stopped $name ($pid)"; return 0; }
    sleep 0.2
  done
  log "$name ($pid) still running after 10 s: KILL"
  kill -KILL "$pid" 2>/dev/null || true
}

slurm() { SLURM_CONF=$CONF timeout 10 "$@"; }

do_stop() {
  local ctld slurmd left
  ctld=$(daemon_pid slurmctld)
  slurmd=$(daemon_pid slurmd)
  if [ -n "$ctld" ] && [ -n "$slurmd" ]; then
    # Cancel the jobs while both daemons run: their slurmstepd TERM the tasks, KILL them after
    # KillWait (5 s), and end.
    slurm scancel --partition=main >/dev/null 2>&1 || true
    for _ in $(seq 30); do
      [ -n "$(cluster_pids steps)" ] || break
      sleep 0.5
    done
  fi
  [ -z "$slurmd" ] || stop_pid "$slurmd" slurmd
  [ -z "$ctld" ] || stop_pid "$ctld" slurmctld
  left=$(cluster_pids | tr '\n' ' ')
  if [ -n "$left" ]; then
    log "killing what is left of the cluster: $left"
    # shellcheck disable=SC2086
    kill -KILL $left 2>/dev/null || true
    for _ in $(seq 20); do
      [ -n "$(cluster_pids)" ] || break
      sleep 0.25
    done
  fi
  rm -f "$DIR/slurmctld.pid" "$DIR/slurmd.pid"
}

node_ready() {
  slurm sinfo -h -o %T 2>/dev/null | grep -xE 'idle|mixed|allocated' >/dev/null
}

listening_ports() { ss -Hltn | awk '{n = split($4, a, ":"); print a[n]}'; }

# The first port from $1 up that nothing listens on and is not in $2.
free_port() {
  local p=$1 used
  used=" $(listening_ports | tr '\n' ' ') $2 "
  while [[ "$used" == *" $p "* ]]; do
    p=$((p + 1))
    [ "$p" -lt 17817 ] || die "no free port in 16817..17816"
  done
  echo "$p"
}

ensure_munge() {
  if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    return 0   # a munged runs: use it (and leave it running)
  fi
  [ -f /etc/munge/munge.key ] || die "/etc/munge/munge.key is missing (is munge installed? deploy/setup.sh)"
  chown munge:munge /etc/munge/munge.key
  chmod 400 /etc/munge/munge.key
  mkdir -p /run/munge
  chown munge:munge /run/munge
  log "starting munged"
  su -s /bin/sh munge -c /usr/sbin/munged </dev/null >/dev/null 2>&1 || true
  for _ in $(seq 20); do
    munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && return 0
    sleep 0.25
  done
  die "munged does not answer (munge -n | unmunge fails); see /var/log/munge/munged.log"
}

write_conf() {
  local node=$1 ctld_port=$2 slurmd_port=$3 cpus mem_mb
  cpus=$(nproc)
  mem_mb=$(( $(awk '/^MemTotal:/ {print $2}' /proc/meminfo) / 1024 - 1024 ))
  [ "$mem_mb" -ge 256 ] || mem_mb=256
  cat > "$CONF" <<EOF
# A private single-node Slurm cluster, written by deploy/slurm/private-cluster.sh at each start.
ClusterName=talus
SlurmctldHost=$node
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$LOG/slurmctld.log
SlurmdLogFile=$LOG/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
ReturnToService=2
MpiDefault=none
# Seconds between SIGTERM and SIGKILL when a job is cancelled or times out.
KillWait=5
InactiveLimit=0
# MinJobAge: Slurm's default, 300 s (how long squeue / scontrol show a finished job).
NodeName=$node CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=main Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
}

show_logs() {
  local f
  for f in "$LOG/slurmctld.log" "$LOG/slurmd.log" "$LOG/slurmctld.out" "$LOG/slurmd.out"; do
    [ -s "$f" ] || continue
    echo "---- last lines of $f" >&2
    tail -n 20 "$f" >&2
  done
}

fail_start() {
  log "$*"
  show_logs
  do_stop
  exit 1
}

do_start() {
  local node ctld_port slurmd_port t0 deadline ready=0 name
  t0=$(date +%s.%N)
  if [ -n "$(daemon_pid slurmctld)" ] && [ -n "$(daemon_pid slurmd)" ] && node_ready; then
    log "already running in $DIR"
    echo "SLURM_CONF=$CONF"
    return 0
  fi
  do_stop   # whatever of an earlier cluster in DIR is left
  ensure_munge
  node=$(hostname -s)
  mkdir -p "$DIR/state" "$DIR/spool" "$LOG"
  rm -rf "${DIR:?}/spool/"*
  deadline=$(( $(date +%s) + 60 ))
  # Two starts at once must not pick the same ports: hold a lock until both daemons listen.
  exec 9> "$PORT_LOCK"
  flock 9
  ctld_port=$(free_port 16817 "")
  slurmd_port=$(free_port $((ctld_port + 1)) "$ctld_port")
  write_conf "$node" "$ctld_port" "$slurmd_port"
  log "starting slurmctld (port $ctld_port) and slurmd (port $slurmd_port) in $DIR"
  for name in slurmctld slurmd; do
    local args=(-f "$CONF")
    [ "$name" = slurmd ] || args+=(-c)   # -c: no jobs of an earlier run
    if ! SLURM_CONF=$CONF "/usr/sbin/$name" "${args[@]}" </dev/null >"$LOG/$name.out" 2>&1 9>&-; then
      exec 9>&-
      fail_start "$name did not start"
    fi
  done
  local locked=1 ports
  while [ "$(date +%s)" -lt "$deadline" ]; do
    if [ "$locked" = 1 ]; then
      ports=" $(listening_ports | tr '\n' ' ') "
      if [[ "$ports" == *" $ctld_port "* && "$ports" == *" $slurmd_port "* ]]; then
        exec 9>&-
        locked=0
      fi
    fi
    for name in slurmctld slurmd; do
      if [ -s "$DIR/$name.pid" ] && [ -z "$(daemon_pid "$name")" ]; then
        [ "$locked" = 0 ] || exec 9>&-
        fail_start "$name exited"
      fi
    done
    if node_ready; then ready=1; break; fi
    sleep 0.5
  done
  [ "$locked" = 0 ] || exec 9>&-
  [ "$ready" = 1 ] || fail_start "the node is not idle after 60 s"
  log "up in $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN {printf "%.1f", b - a}') s (node $node)"
  echo "SLURM_CONF=$CONF"
}

if [ "$action" = start ]; then
  do_start
else
  do_stop
fi
