#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for tests/slurm/ and for big runs without a cluster
# (benchmarks/slurm/README.md "Local cluster and the test"). Everything lives in DIR: a munge
# key and its own munged, slurm.conf (non-default ports picked free), state, spool, logs and pid
# files (and an empty plugstack.conf instead of /etc/slurm's); nothing under /etc is changed and
# no system service is touched. Needs root (SlurmUser=root).
#
#   bash benchmarks/slurm/local_cluster.sh start DIR   # then: export SLURM_CONF=DIR/slurm.conf
#   bash benchmarks/slurm/local_cluster.sh stop DIR    # cancels its jobs, stops its daemons
#
# start leaves munged, slurmctld and slurmd running and waits (at most START_TIMEOUT s, default
# 60) until the node is idle. stop stops exactly the daemons start recorded in DIR/started.pids
# (and their children: slurmscriptd, slurmstepd) and fails if any of them is still alive.
set -euo pipefail

die() {
  echo "local_cluster.sh: $*" >&2
  exit 1
}

# A live process (a zombie has exited: it only waits for its parent to reap it).
alive() {
  local stat
  stat=$(cat "/proc/$1/stat" 2>/dev/null) || return 1
  stat=${stat##*) }
  [[ ${stat%% *} != Z ]]
}

# Processes of the cluster in DIR: a Slurm or munge daemon started with DIR's files on its
# command line or SLURM_CONF=DIR/slurm.conf in its environment (slurmscriptd, slurmstepd).
cluster_processes() {
  local dir=$1 p comm
  for p in /proc/[0-9]*; do
    p=${p#/proc/}
    comm=$(cat "/proc/$p/comm" 2>/dev/null) || continue
    [[ $comm =~ ^(munged|slurmctld|slurmd|slurmscriptd|slurmstepd)$ ]] || continue
    alive "$p" || continue
    if tr '\0' '\n' <"/proc/$p/cmdline" 2>/dev/null | grep -qF -- "$dir/" ||
      tr '\0' '\n' <"/proc/$p/environ" 2>/dev/null | grep -qxF -- "SLURM_CONF=$dir/slurm.conf"; then
      echo "$p"
    fi
  done
}

log_tails() {
  local dir=$1 f
  for f in "$dir"/munge/munged.log "$dir"/log/slurmctld.log "$dir"/log/slurmd.log; do
    [[ -s $f ]] || continue
    echo "---- last lines of $f" >&2
    tail -n 15 "$f" >&2
  done
}

# record NAME PIDFILE DIR: notes the daemon's pid once it has written its pid file (a daemon
# writes it after forking, so maybe just after its starter returned).
record() {
  local began=$SECONDS
  until [[ -s $2 ]]; do
    ((SECONDS - began < 20)) || die "$1 wrote no pid file $2"
    sleep 0.1
  done
  echo "$1 $(cat "$2")" >>"$3"/started.pids
}

# Two free TCP ports (free when asked; the daemons bind them a moment later).
free_ports() {
  python3 -c 'import socket
socks = [socket.socket() for _ in range(2)]
for s in socks: s.bind(("127.0.0.1", 0))
print(*[s.getsockname()[1] for s in socks])'
}

start() {
  local dir=$1
  ((EUID == 0)) || die "start needs root (slurmd runs jobs; the cluster's SlurmUser is root)"
  local tool
  for tool in munged mungekey munge unmunge slurmctld slurmd sinfo python3 timeout; do
    command -v "$tool" >/dev/null || die "no $tool on PATH (Debian: slurm-wlm, munge)"
  done
  mkdir -p -- "$dir"
  dir=$(realpath -- "$dir")
  [[ -n $(cluster_processes "$dir") ]] && die "a cluster in $dir is running; stop it first"
  if [[ -n $(ls -A -- "$dir") ]]; then
    [[ -f $dir/started.pids ]] || die "$dir is not empty and holds no cluster of this script"
    rm -rf -- "${dir:?}"/{munge,state,spool,log,run,slurm.conf,plugstack.conf,started.pids}
  fi
  # munged wants its socket's folders searchable by everyone, up to /.
  chmod 755 "$dir"
  local up=$dir
  while up=$(dirname -- "$up") && [[ $up != / ]]; do
    [[ $(stat -c %A -- "$up") == *[xt] ]] ||
      die "munged needs $up searchable by everyone (chmod o+x $up, or a DIR elsewhere)"
  done
  mkdir -m 755 "$dir"/munge
  mkdir "$dir"/state "$dir"/spool "$dir"/log "$dir"/run
  : >"$dir"/started.pids
  : >"$dir"/plugstack.conf  # no SPANK plugins of the system's Slurm
  # From here a failure stops whatever was started.
  trap 'status=$?; ((status == 0)) || { log_tails "$dir"; stop "$dir" >&2 || true; }' EXIT
  trap 'exit 130' INT
  trap 'exit 143' TERM

  mungekey --create --keyfile="$dir/munge/munge.key" 2>/dev/null ||
    dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
  chmod 0400 "$dir/munge/munge.key"
  local socket=$dir/munge/munge.socket
  munged --key-file="$dir/munge/munge.key" --socket="$socket" \
    --pid-file="$dir/munge/munged.pid" --log-file="$dir/munge/munged.log" \
    --seed-file="$dir/munge/munged.seed" || die "munged did not start"
  record munged "$dir/munge/munged.pid" "$dir"
  munge -n -S "$socket" | unmunge -S "$socket" >/dev/null || die "munged does not answer"

  local node_line node ports
  node_line=$(slurmd -C | head -n 1)  # this node's real CPUs, sockets, cores and memory
  [[ $node_line =~ ^NodeName=([^ ]+) ]] || die "slurmd -C printed no NodeName: $node_line"
  node=${BASH_REMATCH[1]}
  read -r -a ports <<<"$(free_ports)"
  cat >"$dir"/slurm.conf <<EOF
# One-node cluster written by benchmarks/slurm/local_cluster.sh; everything in $dir.
ClusterName=omniplanlocal
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=${ports[0]}
SlurmdPort=${ports[1]}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
PlugStackConfig=$dir/plugstack.conf
# No cgroups, no accounting: nothing outside this folder is needed.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
MailProg=/bin/true
$node_line NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=local Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
  # In the daemons' environment too: it marks their children (slurmscriptd, slurmstepd) as ours.
  export SLURM_CONF=$dir/slurm.conf
  slurmctld -f "$SLURM_CONF" || die "slurmctld did not start"
  record slurmctld "$dir/run/slurmctld.pid" "$dir"
  slurmd -f "$SLURM_CONF" -N "$node" || die "slurmd did not start"
  record slurmd "$dir/run/slurmd.pid" "$dir"

  local timeout=${START_TIMEOUT:-60} began=$SECONDS state=""
  while ((SECONDS - began < timeout)); do
    state=$(timeout 20 sinfo -h -N -n "$node" -o %T 2>/dev/null || true)
    [[ $state == idle ]] && break
    while read -r name pid; do
      alive "$pid" || die "$name (pid $pid) exited"
    done <"$dir"/started.pids
    sleep 0.5
  done
  [[ $state == idle ]] || die "node $node not idle after $timeout s (state: '${state:-no answer}')"
  trap - EXIT INT TERM
  echo "local Slurm cluster up in $dir: node $node ($(grep -o 'CPUs=[0-9]*' <<<"$node_line")," \
    "partition local), ports ${ports[*]}"
  echo "export SLURM_CONF=$dir/slurm.conf"
}

# stop_pid NAME PID: TERM, then KILL after 15 s.
stop_pid() {
  local name=$1 pid=$2 began=$SECONDS
  alive "$pid" || return 0
  kill -TERM "$pid" 2>/dev/null || true
  while alive "$pid" && ((SECONDS - began < 15)); do sleep 0.2; done
  if alive "$pid"; then
    echo "local_cluster.sh: $name (pid $pid) ignored SIGTERM; killing it" >&2
    kill -KILL "$pid" 2>/dev/null || true
    sleep 0.5
  fi
}

stop() {
  local dir=$1
  [[ -d $dir ]] || die "no folder $dir"
  dir=$(realpath -- "$dir")
  [[ -f $dir/started.pids ]] || die "$dir holds no cluster of this script (no started.pids)"
  declare -A pids=()
  local name pid
  while read -r name pid; do
    # Only a process that is still the daemon started there (pids are reused).
    if alive "$pid" && grep -qF -- "$dir/" "/proc/$pid/cmdline" 2>/dev/null; then
      pids[$name]=$pid
    fi
  done <"$dir"/started.pids
  # Jobs first, while slurmd can still end their steps (else slurmstepd outlives slurmd).
  if [[ -n ${pids[slurmctld]:-} && -n ${pids[slurmd]:-} ]]; then
    export SLURM_CONF=$dir/slurm.conf
    local jobs began=$SECONDS
    # Client calls bounded: one waits minutes for a slurmctld that does not answer.
    jobs=$(timeout 20 squeue -h -o %F 2>/dev/null | sort -u || true)
    if [[ -n $jobs ]]; then
      # shellcheck disable=SC2086
      timeout 20 scancel $jobs 2>/dev/null || true
      while [[ -n $(timeout 20 squeue -h 2>/dev/null) ]] && ((SECONDS - began < 30)); do
        sleep 0.5
      done
    fi
  fi
  for name in slurmd slurmctld munged; do
    [[ -z ${pids[$name]:-} ]] || stop_pid "$name" "${pids[$name]}"
  done
  # Children that outlived their daemon.
  for pid in $(cluster_processes "$dir"); do
    stop_pid "$(cat "/proc/$pid/comm" 2>/dev/null || echo process)" "$pid"
  done
  local left
  left=$(cluster_processes "$dir")
  if [[ -n $left ]]; then
    # shellcheck disable=SC2086
    ps -o pid,args -p "$(echo $left | tr ' ' ,)" >&2 || true
    die "processes of the cluster in $dir are still running (above)"
  fi
  echo "local Slurm cluster in $dir stopped"
}

case ${1:-} in
  start | stop)
    (($# == 2)) || die "usage: local_cluster.sh start|stop DIR"
    "$1" "$2"
    ;;
  *) die "usage: local_cluster.sh start|stop DIR" ;;
esac
