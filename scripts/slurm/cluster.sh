#!/usr/bin/env bash
# A private single-node Slurm cluster on this machine, for tests (Debian 12's slurm-wlm 22.05 + munge).
#
# Usage: scripts/slurm/cluster.sh start|stop|status|env
#   start   installs slurm-wlm and munge if missing, writes a config for one node (this machine's CPUs
#           and memory) into the state directory, starts munged, slurmctld and slurmd as the calling
#           user (root in CI) in the background and waits until sinfo shows the node idle. Idempotent:
#           a cluster already running from the same state directory is left as it is.
#   stop    cancels the cluster's jobs, stops exactly the daemons `start` recorded (by pid and start
#           time, TERM then KILL after MWARP_SLURM_STOP_TIMEOUT s) and waits until they have exited,
#           then ends any slurmstepd those daemons left behind. The logs stay in the state directory.
#   status  prints each daemon's pid and state and `sinfo`; exit 0 all running, 3 not started/stopped,
#           1 partly running (a daemon died).
#   env     prints `export SLURM_CONF=...` for this cluster: eval "$(scripts/slurm/cluster.sh env)".
#
# Environment:
#   MWARP_SLURM_DIR            state directory (default ${TMPDIR:-/tmp}/mwarp-slurm). Everything the
#                              cluster writes is in it: slurm.conf, munge key/socket, state, spool,
#                              logs, pids. At most 64 bytes long (Unix socket paths inside it).
#   MWARP_SLURM_PORT           first TCP port tried for slurmctld (default 16817); slurmd takes the
#                              next one. Ports in use are skipped, so two clusters can coexist.
#   MWARP_SLURM_START_TIMEOUT  seconds to wait for the node to become idle (default 60).
#   MWARP_SLURM_STOP_TIMEOUT   seconds to wait for each daemon to exit after SIGTERM (default 15).
# Commands (sinfo, sbatch, squeue, scancel) reach this cluster only with SLURM_CONF set to
# $MWARP_SLURM_DIR/slurm.conf; a system-wide /etc/slurm is never read or written, and the packages'
# own services are never started (no systemd in CI containers; Debian's policy-rc.d blocks them).
#
# Container notes: no cgroup plugin is used (ProctrackType=proctrack/linuxproc, TaskPlugin=task/none,
# no accounting, no cgroup.conf), so it runs without cgroup v2 controllers or systemd. Each daemon
# runs in the foreground mode (-D / -F) as a background child, so its pid is known exactly; the
# daemons carry MWARP_SLURM_DAEMON_OF=<state dir> in their environment, which is how `stop` finds the
# slurmstepd processes they forked (and nothing else).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
dir=${MWARP_SLURM_DIR:-${TMPDIR:-/tmp}/mwarp-slurm}
conf=$dir/slurm.conf
pids_file=$dir/pids
node=mwarp-node
start_timeout=${MWARP_SLURM_START_TIMEOUT:-60}
stop_timeout=${MWARP_SLURM_STOP_TIMEOUT:-15}

say() { echo "cluster: $*" >&2; }
die() { say "error: $*"; exit 1; }

# Field 22 of /proc/PID/stat (start time in clock ticks since boot): with the pid it names one
# process for good, even if the pid is reused later. Empty if PID is gone or a zombie.
start_time() {
  local stat rest
  stat=$(cat "/proc/$1/stat" 2>/dev/null) || return 0
  rest=${stat##*) }
  local -a f
  read -ra f <<<"$rest"
  [[ ${f[0]} != Z && ${f[0]} != X ]] || return 0
  echo "${f[19]}"
}

alive() {  # alive PID STARTTIME
  [[ -n $1 && $(start_time "$1") == "$2" ]]
}

# Prints "name pid starttime" lines of the recorded daemons.
recorded() {
  [[ -f $pids_file ]] && cat "$pids_file"
  return 0
}

log_tails() {
  local f
  for f in "$dir"/log/*.log; do
    [[ -f $f ]] || continue
    echo "----- last lines of $f" >&2
    tail -n 25 "$f" >&2
  done
}

port_free() {
  ! (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null
}

# Launches a daemon in the foreground mode as a background child and records its pid.
launch() {  # launch NAME LOG COMMAND...
  local name=$1 log=$2
  shift 2
  MWARP_SLURM_DAEMON_OF=$dir SLURM_CONF=$conf "$@" </dev/null >>"$log" 2>&1 &
  local pid=$!
  local st=""
  for _ in 1 2 3 4 5 6 7 8 9 10; do
    st=$(start_time "$pid")
    [[ -n $st ]] && break
    sleep 0.05
  done
  [[ -n $st ]] || { log_tails; die "$name exited at once (see $log)"; }
  echo "$name $pid $st" >>"$pids_file"
  say "started $name (pid $pid)"
}

write_conf() {
  local host cpus mem topo line
  host=$(hostname -s 2>/dev/null || hostname)
  # slurmd -C prints this machine's topology as slurm sees it, e.g.
  # "NodeName=vm CPUs=2 Boards=1 SocketsPerBoard=1 CoresPerSocket=2 ThreadsPerCore=1 RealMemory=24105".
  line=$(slurmd -C 2>/dev/null | head -n 1 || true)
  topo=""
  if [[ $line =~ (CPUs=[0-9]+).*(Boards=[0-9]+).*(SocketsPerBoard=[0-9]+).*(CoresPerSocket=[0-9]+).*(ThreadsPerCore=[0-9]+).*RealMemory=([0-9]+) ]]; then
    topo="${BASH_REMATCH[1]} ${BASH_REMATCH[2]} ${BASH_REMATCH[3]} ${BASH_REMATCH[4]} ${BASH_REMATCH[5]}"
    mem=${BASH_REMATCH[6]}
  else
    cpus=$(nproc)
    topo="CPUs=$cpus"
    mem=$(($(awk '/^MemTotal:/ {print $2}' /proc/meminfo) / 1024))
  fi
  # Declare a little less memory than the node reports, so rounding never drains the node.
  mem=$((mem * 95 / 100))

  local port=${MWARP_SLURM_PORT:-16817}
  while ! port_free "$port" || ! port_free "$((port + 1))"; do
    port=$((port + 2))
    ((port < ${MWARP_SLURM_PORT:-16817} + 200)) || die "no two free TCP ports near ${MWARP_SLURM_PORT:-16817}"
  done

  local user
  user=$(id -un)
  cat >"$conf" <<CONF
# Written by scripts/slurm/cluster.sh for a private test cluster; rewritten at every start.
ClusterName=mwarptest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=$user
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket.2
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
PlugStackConfig=$dir/plugstack.conf
# No cgroups, no accounting: works in containers without cgroup v2 controllers or systemd.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SwitchType=switch/none
MpiDefault=none
MailProg=/bin/true
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
SlurmdTimeout=60
InactiveLimit=0
KillWait=5
MinJobAge=60
NodeName=$node NodeHostname=$host NodeAddr=127.0.0.1 $topo RealMemory=$mem State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
  : >"$dir/plugstack.conf"
}

wait_idle() {
  local deadline=$((SECONDS + start_timeout)) state="" name pid st
  while ((SECONDS < deadline)); do
    while read -r name pid st; do
      alive "$pid" "$st" || { log_tails; die "$name (pid $pid) died during start-up"; }
    done < <(recorded)
    state=$(SLURM_CONF=$conf sinfo -h -n "$node" -o %T 2>/dev/null || true)
    case $state in
      idle) return 0 ;;
      *drain* | *down* | *inval* | *fail*)
        # A node that registered with a mismatch says why; ReturnToService=2 revives a plain "down".
        SLURM_CONF=$conf scontrol update nodename="$node" state=resume >/dev/null 2>&1 || true ;;
    esac
    sleep 0.5
  done
  SLURM_CONF=$conf sinfo -N -l >&2 || true
  SLURM_CONF=$conf scontrol show node "$node" >&2 || true
  log_tails
  die "node $node not idle after ${start_timeout} s (last state: '${state:-no answer}')"
}

start_failed() {
  local rc=$?
  ((rc == 0)) && return 0
  say "start failed: stopping what it started"
  cmd_stop || true
  exit "$rc"
}

cmd_start() {
  if [[ -f $pids_file ]]; then
    local n=0 up=0 name pid st
    while read -r name pid st; do
      n=$((n + 1))
      if alive "$pid" "$st"; then up=$((up + 1)); fi
    done < <(recorded)
    if ((n == 3 && up == 3)); then
      say "already running from $dir"
      return 0
    fi
    say "stale or partial cluster in $dir: stopping it first"
    cmd_stop
  fi
  # Unix socket paths are limited to 107 bytes: munge's is $dir/munge/munge.socket.2, slurmstepd's
  # $dir/spool/mwarp-node_<job>.<step> (up to ~40 bytes after $dir).
  ((${#dir} <= 64)) || die "MWARP_SLURM_DIR=$dir is longer than 64 bytes (Unix socket paths in it would not fit): choose a shorter one"
  "$here/../ensure-packages.sh" slurm-wlm munge
  local t0=$SECONDS
  mkdir -p "$dir"/{munge,state,spool,log,run}
  chmod 0711 "$dir/munge"  # munged wants its socket's directory searchable by all; the key is 0400
  rm -rf "${dir:?}/state/"* "${dir:?}/spool/"* "$dir"/run/*.pid "$dir/munge/munge.socket.2"*
  if [[ ! -s $dir/munge/munge.key ]]; then
    if command -v mungekey >/dev/null; then
      mungekey --create --keyfile="$dir/munge/munge.key" >/dev/null
    else
      dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
    fi
  fi
  chmod 0400 "$dir/munge/munge.key"
  write_conf
  : >"$pids_file"

  # Any failure from here on stops what was started, so a failed start leaves nothing running.
  trap start_failed EXIT
  launch munged "$dir/log/munged.log" munged --foreground --force \
    --socket="$dir/munge/munge.socket.2" --key-file="$dir/munge/munge.key" \
    --pid-file="$dir/munge/munged.pid" --log-file="$dir/log/munged.log" \
    --seed-file="$dir/munge/munged.seed"
  local deadline=$((SECONDS + 10))
  until munge -n -S "$dir/munge/munge.socket.2" 2>/dev/null |
      unmunge -S "$dir/munge/munge.socket.2" >/dev/null 2>&1; do
    ((SECONDS < deadline)) || { log_tails; die "munged does not answer on $dir/munge/munge.socket.2"; }
    sleep 0.1
  done
  # -c: start from a clean state (no jobs or node states from an earlier run in this directory).
  launch slurmctld "$dir/log/slurmctld.stderr.log" slurmctld -D -c -f "$conf"
  launch slurmd "$dir/log/slurmd.stderr.log" slurmd -D -N "$node" -f "$conf"
  wait_idle
  trap - EXIT
  say "node $node idle after $((SECONDS - t0)) s; export SLURM_CONF=$conf"
}

# Processes forked by our daemons (slurmstepd), found by the marker in their environment.
strays() {
  local e p
  for e in /proc/[0-9]*/environ; do
    p=${e#/proc/}
    p=${p%/environ}
    [[ $p != "$$" ]] || continue
    if grep -qzxF "MWARP_SLURM_DAEMON_OF=$dir" "$e" 2>/dev/null; then
      [[ -n $(start_time "$p") ]] && echo "$p"
    fi
  done
  return 0
}

stop_one() {  # stop_one NAME PID STARTTIME
  local name=$1 pid=$2 st=$3
  if ! alive "$pid" "$st"; then
    say "$name (pid $pid) was not running"
    return 0
  fi
  kill -TERM "$pid" 2>/dev/null || true
  local deadline=$((SECONDS + stop_timeout))
  while alive "$pid" "$st" && ((SECONDS < deadline)); do sleep 0.1; done
  if alive "$pid" "$st"; then
    say "$name (pid $pid) still running ${stop_timeout} s after SIGTERM: SIGKILL"
    kill -KILL "$pid" 2>/dev/null || true
    deadline=$((SECONDS + 5))
    while alive "$pid" "$st" && ((SECONDS < deadline)); do sleep 0.1; done
  fi
  if alive "$pid" "$st"; then
    say "error: $name (pid $pid) survived SIGKILL"
    return 1
  fi
  say "stopped $name (pid $pid)"
}

cmd_stop() {
  if [[ ! -f $pids_file ]]; then
    say "no cluster recorded in $dir"
    return 0
  fi
  local -A pid_of=() st_of=()
  local name pid st failed=0
  while read -r name pid st; do
    pid_of[$name]=$pid
    st_of[$name]=$st
  done < <(recorded)
  if [[ -n ${pid_of[slurmctld]:-} ]] && alive "${pid_of[slurmctld]}" "${st_of[slurmctld]}"; then
    local jobs
    jobs=$(SLURM_CONF=$conf timeout 10 squeue -h -o %A 2>/dev/null | tr '\n' ' ' || true)
    if [[ -n ${jobs// /} ]]; then
      say "cancelling jobs $jobs"
      # shellcheck disable=SC2086
      SLURM_CONF=$conf timeout 10 scancel $jobs 2>/dev/null || true
      local deadline=$((SECONDS + 15))
      while [[ -n $(SLURM_CONF=$conf timeout 5 squeue -h -t running,completing -o %A 2>/dev/null) ]] &&
          ((SECONDS < deadline)); do
        sleep 0.2
      done
    fi
  fi
  for name in slurmd slurmctld munged; do
    [[ -n ${pid_of[$name]:-} ]] || continue
    stop_one "$name" "${pid_of[$name]}" "${st_of[$name]}" || failed=1
  done
  local p
  for p in $(strays); do
    say "ending left-over process $p ($(tr '\0' ' ' <"/proc/$p/cmdline" 2>/dev/null))"
    kill -KILL "$p" 2>/dev/null || true
  done
  sleep 0.2
  if [[ -n $(strays) ]]; then
    say "error: processes of this cluster still running: $(strays | tr '\n' ' ')"
    failed=1
  fi
  ((failed)) && return 1
  rm -f "$pids_file"
  say "stopped (logs kept in $dir/log)"
}

cmd_status() {
  if [[ ! -f $pids_file ]]; then
    echo "not running (no cluster recorded in $dir)"
    return 3
  fi
  local n=0 up=0 name pid st
  while read -r name pid st; do
    n=$((n + 1))
    if alive "$pid" "$st"; then
      up=$((up + 1))
      echo "$name pid $pid running"
    else
      echo "$name pid $pid not running"
    fi
  done < <(recorded)
  if ((up > 0)); then
    SLURM_CONF=$conf timeout 10 sinfo -N -o "%N %T %c %m %P" || true
  fi
  ((n > 0 && up == n)) && return 0
  ((up == 0)) && return 3
  return 1
}

case ${1:-} in
  start) cmd_start ;;
  stop) cmd_stop ;;
  status) cmd_status ;;
  env) echo "export SLURM_CONF=$conf" ;;
  *) echo "usage: $0 start|stop|status|env   (state in \$MWARP_SLURM_DIR, default $dir)" >&2; exit 2 ;;
esac
