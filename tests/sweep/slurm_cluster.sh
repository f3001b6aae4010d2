#!/usr/bin/env bash
# A throw-away, one-node Slurm cluster on localhost, for tests that need a real scheduler
# (the `slurm` ctest label: `caerl sweep --backend slurm`).
#
#   slurm_cluster.sh install     apt-get install slurm-wlm and munge, only if they are missing
#   slurm_cluster.sh start DIR   start munged (unless one already runs), slurmctld and slurmd,
#                                everything but munge living in DIR; wait until the node is idle
#   slurm_cluster.sh stop DIR    stop the daemons that `start DIR` started, and only those
#
# Callers point the Slurm clients at the cluster with `export SLURM_CONF=DIR/slurm.conf`.
# Everything Slurm writes (config, state, spool, pid files, logs) lives in DIR, so no system
# config under /etc/slurm is read or changed and nothing is left running after `stop`. Munge
# has to use the system key and socket (/etc/munge, /run/munge): the Slurm plugins talk to the
# default socket. Needs root (slurmd runs jobs as their owners; SlurmUser=root keeps it simple).
#
# Environment knobs: SLURM_TEST_TIMEOUT (seconds to wait for the node to become idle, 60),
# SLURM_TEST_CTLD_PORT / SLURM_TEST_SLURMD_PORT (6817 / 6818).
set -euo pipefail

prog=$(basename "$0")
die() { echo "$prog: error: $*" >&2; exit 1; }
log() { echo "$prog: $*" >&2; }

# ---------------------------------------------------------------------------------------------
# install

have_slurm() {
  dpkg -s slurm-wlm munge >/dev/null 2>&1 &&
    command -v slurmctld >/dev/null && command -v slurmd >/dev/null &&
    command -v sbatch >/dev/null && command -v munged >/dev/null
}

cmd_install() {
  have_slurm && return 0
  [[ $(id -u) -eq 0 ]] || die "slurm-wlm/munge are not installed and we are not root to install them"
  log "installing slurm-wlm and munge with apt-get"
  # Package scripts must not start system-wide daemons: `start` runs its own. Docker-style
  # images already have a policy-rc.d that forbids it; add a temporary one if there is none.
  local policy=/usr/sbin/policy-rc.d
  if [[ ! -e $policy ]]; then
    printf '#!/bin/sh\nexit 101\n' > "$policy"
    chmod 755 "$policy"
    # shellcheck disable=SC2064  # expand now: $policy is local
    trap "rm -f '$policy'" EXIT
  fi
  export DEBIAN_FRONTEND=noninteractive
  local apt=(apt-get -qq -y -o Dpkg::Use-Pty=0 install --no-install-recommends slurm-wlm munge)
  # a fresh machine may have no (or stale) package lists: update once and retry
  local apt_log
  apt_log=$(mktemp)
  if ! "${apt[@]}" >"$apt_log" 2>&1; then
    apt-get -qq update >>"$apt_log" 2>&1 || true
    "${apt[@]}" >>"$apt_log" 2>&1 ||
      { tail -n 30 "$apt_log" >&2; die "apt-get install slurm-wlm munge failed"; }
  fi
  rm -f "$apt_log"
  have_slurm || die "slurm-wlm/munge installed but slurmctld/slurmd/sbatch/munged not found"
  log "installed $(dpkg-query -W -f '${Package} ${Version}' slurm-wlm)"
}

# ---------------------------------------------------------------------------------------------
# helpers for start/stop

# is PID alive and running the program NAME? (guards against a recycled pid). A zombie counts as
# gone: the daemons are reparented to PID 1, which in a container may be slow to reap them.
pid_is() {
  local pid=$1 name=$2 stat
  [[ $pid =~ ^[0-9]+$ ]] || return 1
  stat=$(cat "/proc/$pid/stat" 2>/dev/null) || return 1   # "pid (comm) state ..."
  [[ $stat == "$pid ($name) "* && ${stat#*) } != Z* ]]
}

# last lines of a daemon's log, for error messages
show_log() {
  local name=$1 file=$2
  echo "----- last lines of $name log ($file) -----" >&2
  if [[ -s $file ]]; then tail -n 25 "$file" >&2; else echo "(empty or missing)" >&2; fi
  echo "-----" >&2
}

# does something listen on 127.0.0.1:PORT?
port_busy() { (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }

munge_works() { munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1; }

# stop the daemon whose pid we recorded in DIR/pids/NAME.pid; never fails
stop_daemon() {
  local dir=$1 name=$2 pidfile=$1/pids/$2.pid pid
  [[ -f $pidfile ]] || return 0
  pid=$(cat "$pidfile" 2>/dev/null || true)
  if pid_is "$pid" "$name"; then
    kill -TERM "$pid" 2>/dev/null || true
    for _ in $(seq 50); do pid_is "$pid" "$name" || break; sleep 0.1; done
    if pid_is "$pid" "$name"; then
      log "$name (pid $pid) did not exit after SIGTERM, sending SIGKILL"
      kill -KILL "$pid" 2>/dev/null || true
      for _ in $(seq 30); do pid_is "$pid" "$name" || break; sleep 0.1; done
    fi
    if pid_is "$pid" "$name"; then log "warning: $name (pid $pid) is still running"
    else log "stopped $name (pid $pid)"; fi
  fi
  rm -f "$pidfile"
}

# ---------------------------------------------------------------------------------------------
# start

ensure_munge_key() {
  local key=/etc/munge/munge.key
  id munge >/dev/null 2>&1 || die "no 'munge' user (is the munge package installed?)"
  install -d -o munge -g munge -m 0700 /etc/munge
  if [[ ! -s $key ]]; then
    log "creating munge key $key"
    if command -v mungekey >/dev/null; then
      mungekey --create --keyfile="$key" --force
    else
      dd if=/dev/urandom of="$key" bs=1 count=1024 status=none
    fi
  fi
  chown munge:munge "$key"
  chmod 0400 "$key"
}

start_munged() {
  local dir=$1
  rm -f "$dir/munged.ours"
  if munge_works; then
    log "munged is already running; using it"
    return 0
  fi
  ensure_munge_key
  install -d -o munge -g munge -m 0755 /run/munge
  install -d -o munge -g munge -m 0700 /var/lib/munge
  install -d -o munge -g munge -m 0700 /var/log/munge
  rm -f /run/munge/munged.pid
  runuser -u munge -- munged </dev/null >"$dir/log/munged.stdout" 2>&1 ||
    { cat "$dir/log/munged.stdout" >&2; show_log munged /var/log/munge/munged.log; die "munged failed to start"; }
  for _ in $(seq 50); do munge_works && break; sleep 0.1; done
  munge_works || { show_log munged /var/log/munge/munged.log; die "munged started but munge -n | unmunge fails"; }
  local pid
  pid=$(cat /run/munge/munged.pid 2>/dev/null || true)
  pid_is "$pid" munged || pid=$(pgrep -u munge -x -n munged || true)
  [[ -n $pid ]] || die "munged runs but its pid is unknown"
  echo "$pid" > "$dir/pids/munged.pid"
  touch "$dir/munged.ours"
  log "started munged (pid $pid)"
}

write_conf() {
  local dir=$1 host cpus mem_mb real_mb
  host=$(hostname -s)
  cpus=$(nproc)
  mem_mb=$(( $(awk '/^MemTotal:/ {print $2}' /proc/meminfo) / 1024 ))
  # a bit under what slurmd will measure, or the node is drained for "Low RealMemory"
  real_mb=$(( mem_mb - mem_mb / 20 - 64 ))
  cat > "$dir/slurm.conf" <<EOF
# Written by tests/sweep/slurm_cluster.sh: a one-node test cluster on localhost.
ClusterName=caerltest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=${SLURM_TEST_CTLD_PORT:-6817}
SlurmdPort=${SLURM_TEST_SLURMD_PORT:-6818}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
MailProg=/bin/true
# no cgroups: plain process tracking, no task binding
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
# without a default, a job with no --mem would take the whole node's memory and tasks would run
# one at a time
DefMemPerCPU=$(( real_mb / cpus ))
ReturnToService=2
# no accounting, no job completion log
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
# everything lives in $dir
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool/slurmd
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
# short timeouts: fast start-up, fast clean-up
SlurmctldTimeout=30
SlurmdTimeout=30
MessageTimeout=10
InactiveLimit=0
KillWait=5
Waittime=0
# finished jobs stay visible (squeue -t all, scontrol show job) for 5 minutes, for diagnostics
MinJobAge=300
SchedulerParameters=sched_interval=5,bf_interval=5
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$real_mb State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
}

# start a slurm daemon (NAME = slurmctld | slurmd) in the background, record its pid
start_slurm_daemon() {
  local dir=$1 name=$2 pid=
  "$name" -f "$dir/slurm.conf" </dev/null >"$dir/log/$name.stdout" 2>&1 ||
    { cat "$dir/log/$name.stdout" >&2; show_log "$name" "$dir/log/$name.log"; die "$name failed to start"; }
  # the daemon forks; its child writes the pid file
  for _ in $(seq 100); do
    pid=$(cat "$dir/run/$name.pid" 2>/dev/null || true)
    pid_is "$pid" "$name" && break
    pid=
    sleep 0.1
  done
  if [[ -z $pid ]]; then
    cat "$dir/log/$name.stdout" >&2
    show_log "$name" "$dir/log/$name.log"
    die "$name did not come up (no live pid in $dir/run/$name.pid)"
  fi
  echo "$pid" > "$dir/pids/$name.pid"
  log "started $name (pid $pid)"
}

cmd_start() {
  [[ $# -eq 1 ]] || die "usage: $prog start DIR"
  [[ $(id -u) -eq 0 ]] || die "start needs root"
  have_slurm || die "slurm-wlm/munge are not installed (run '$prog install')"
  mkdir -p "$1"
  local dir
  dir=$(cd "$1" && pwd -P)
  # leftovers of an earlier run in DIR: its daemons, if still alive, then its state
  cmd_stop "$dir" || true
  rm -rf "$dir/state" "$dir/spool" "$dir/run" "$dir/log" "$dir/pids" "$dir/munged.ours"
  mkdir -p "$dir/state" "$dir/spool/slurmd" "$dir/run" "$dir/log" "$dir/pids"
  # another cluster on our ports would answer our clients: refuse rather than test against it
  local port
  for port in "${SLURM_TEST_CTLD_PORT:-6817}" "${SLURM_TEST_SLURMD_PORT:-6818}"; do
    port_busy "$port" && die "port $port on 127.0.0.1 is already in use (another Slurm running?);" \
      "stop it or set SLURM_TEST_CTLD_PORT / SLURM_TEST_SLURMD_PORT"
  done

  # from here on, a failure stops whatever this start got running
  # shellcheck disable=SC2064  # expand now: $dir is local
  trap "cmd_stop '$dir'" EXIT
  start_munged "$dir"
  write_conf "$dir"
  export SLURM_CONF=$dir/slurm.conf
  local host t0 timeout=${SLURM_TEST_TIMEOUT:-60}
  host=$(hostname -s)
  t0=$SECONDS
  start_slurm_daemon "$dir" slurmctld
  # slurmctld writes its pid file before it binds its port: wait until it answers
  until scontrol ping 2>/dev/null | grep -q 'is UP'; do
    pid_is "$(cat "$dir/pids/slurmctld.pid")" slurmctld ||
      { show_log slurmctld "$dir/log/slurmctld.log"; die "slurmctld exited during start-up"; }
    (( SECONDS - t0 < timeout )) ||
      { show_log slurmctld "$dir/log/slurmctld.log"; die "slurmctld does not answer after ${timeout}s"; }
    sleep 0.2
  done
  start_slurm_daemon "$dir" slurmd

  local state=
  while :; do
    for d in slurmctld slurmd; do
      pid_is "$(cat "$dir/pids/$d.pid")" "$d" || { show_log "$d" "$dir/log/$d.log"; die "$d exited during start-up"; }
    done
    state=$(sinfo -h -n "$host" -o %T 2>/dev/null | head -n 1 || true)
    [[ $state == idle ]] && break
    # an invalid or drained node (e.g. config vs hardware mismatch) will not become idle by itself
    if [[ $state == inval* || $state == drain* ]] || (( SECONDS - t0 >= timeout )); then
      sinfo -N -l >&2 || true
      scontrol show node "$host" >&2 || true
      show_log slurmctld "$dir/log/slurmctld.log"
      show_log slurmd "$dir/log/slurmd.log"
      die "node $host is not idle after $(( SECONDS - t0 ))s (state: '${state:-none}')"
    fi
    sleep 0.5
  done
  trap - EXIT
  log "cluster up in $(( SECONDS - t0 ))s: node $host idle"
  echo "export SLURM_CONF=$dir/slurm.conf"
}

# ---------------------------------------------------------------------------------------------
# stop

cmd_stop() {
  [[ $# -eq 1 ]] || die "usage: $prog stop DIR"
  local dir=$1
  [[ -d $dir ]] || return 0
  dir=$(cd "$dir" && pwd -P)
  # cancel jobs still on our cluster so their slurmstepd processes go away with slurmd
  if [[ -f $dir/pids/slurmctld.pid && -f $dir/slurm.conf ]] &&
     pid_is "$(cat "$dir/pids/slurmctld.pid")" slurmctld; then
    local jobs
    jobs=$(SLURM_CONF=$dir/slurm.conf timeout 10 squeue -h -o %A 2>/dev/null || true)
    if [[ -n $jobs ]]; then
      log "cancelling jobs left on the cluster: ${jobs//$'\n'/ }"
      # shellcheck disable=SC2086
      SLURM_CONF=$dir/slurm.conf timeout 10 scancel $jobs 2>/dev/null || true
      for _ in $(seq 20); do
        [[ -z $(SLURM_CONF=$dir/slurm.conf timeout 5 squeue -h -o %A 2>/dev/null) ]] && break
        sleep 0.5
      done
    fi
  fi
  stop_daemon "$dir" slurmd
  stop_daemon "$dir" slurmctld
  if [[ -f $dir/munged.ours ]]; then
    stop_daemon "$dir" munged
    rm -f "$dir/munged.ours"
  fi
  return 0
}

# ---------------------------------------------------------------------------------------------

case ${1:-} in
  install) shift; cmd_install "$@" ;;
  start)   shift; cmd_start "$@" ;;
  stop)    shift; cmd_stop "$@" ;;
  *) echo "usage: $prog install | start DIR | stop DIR" >&2; exit 2 ;;
esac
