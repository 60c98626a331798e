#!/usr/bin/env bash
# benchmarks/slurm/bench.sbatch against a real Slurm: a one-node cluster of its own
# (benchmarks/slurm/local_cluster.sh: own munged and key, own slurm.conf and ports, all in a
# temporary folder) runs the 4-task job array over 2 maps and the merge job; the merged logs'
# per-run records must equal those of one unsharded `omniplan bench` of the same settings, and
# the SQLite database must hold the 4 runs. Every daemon it started is stopped, also on failure,
# and checked gone. Installs nothing; needs root and Debian's slurm-wlm and munge (exit 77, a
# CTest skip, without root).
#
#   bash tests/slurm/test_slurm_array.sh OMNIPLAN SOURCE_DIR
#
# Timeouts (MERGE_TIMEOUT, default 240 s) are upper bounds only: it polls, never assumes a time.
set -euo pipefail
(($# == 2)) || {
  echo "usage: test_slurm_array.sh OMNIPLAN SOURCE_DIR" >&2
  exit 2
}
omniplan=$(realpath -- "$1")
src=$(realpath -- "$2")
cluster_script=$src/benchmarks/slurm/local_cluster.sh
began=$SECONDS

fail() {
  echo "test_slurm_array: FAIL: $*" >&2
  exit 1
}

((EUID == 0)) || {
  echo "test_slurm_array: skipped: needs root (the local cluster's slurmd runs as root)"
  exit 77
}
for tool in munged mungekey slurmctld slurmd sbatch scontrol sinfo python3 timeout; do
  command -v "$tool" >/dev/null || fail "no $tool on PATH (Debian: slurm-wlm munge python3)"
done
[[ -x $omniplan ]] || fail "no omniplan program $omniplan"

tmp=$(mktemp -d "${TMPDIR:-/tmp}/omniplan-slurm-test.XXXXXX")
chmod 755 "$tmp"  # munged's socket folder must be searchable by everyone, up to /
cluster=$tmp/cluster
cluster_up=0  # until then, start prints the daemons' logs itself when it fails

# Tails of the daemons' logs that report an error (not counting a fresh slurmctld's "error:
# Could not open ... state file" and "NOTE: Trying backup state save file").
daemon_logs() {
  local f
  for f in "$cluster"/munge/munged.log "$cluster"/log/slurmctld.log "$cluster"/log/slurmd.log; do
    [[ -s $f ]] || continue
    grep -viE 'state file|backup state' "$f" | grep -qiE 'error|fatal' || continue
    echo "---- last lines of ${f#"$tmp"/}" >&2
    tail -n 20 "$f" >&2
  done
}

# The daemons local_cluster.sh started (DIR/started.pids) that are no longer running.
alive() {  # a process can exit between the test and the read: then it is not alive
  local stat
  stat=$(cat "/proc/$1/stat" 2>/dev/null) || return 1
  stat=${stat##*) }
  [[ ${stat%% *} != Z ]]
}
gone_daemons() {
  while read -r name pid; do alive "$pid" || echo "$name (pid $pid)"; done <"$cluster"/started.pids
}

cleanup() {
  local status=$? left
  trap - EXIT
  ((status == 0 || ! cluster_up)) || daemon_logs
  if [[ -f $cluster/started.pids ]]; then
    bash "$cluster_script" stop "$cluster" >/dev/null || status=1
    # Independently of stop's own check: the recorded pids, and anything naming the folder. A
    # child still exiting (slurmstepd, slurmscriptd) when stop returns gets 10 s to be gone.
    local tries=0
    while left=$(
      while read -r _ pid; do alive "$pid" && echo "$pid"; done <"$cluster"/started.pids
      pgrep -f -- "$tmp/" || true
    ) && [[ -n $left ]] && ((tries++ < 20)); do
      sleep 0.5
    done
    if [[ -n $left ]]; then
      echo "test_slurm_array: FAIL: daemons of the test still running:" >&2
      # shellcheck disable=SC2086
      ps -o pid,args -p "$(echo $left | tr ' ' ,)" >&2 || true
      status=1
    fi
  fi
  rm -rf -- "$tmp"
  if ((status == 0)); then
    echo "test_slurm_array: PASS in $((SECONDS - began)) s"
  else
    echo "test_slurm_array: failed (exit $status) after $((SECONDS - began)) s" >&2
  fi
  exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT  # the EXIT trap then stops the daemons
trap 'exit 143' TERM

bash "$cluster_script" start "$cluster" || fail "the local Slurm cluster did not start (above)"
cluster_up=1
export SLURM_CONF=$cluster/slurm.conf

maps=("$src/maps/open_field.json" "$src/maps/corridor.json")
settings=(--planners SST --runs 2 --time-limit 5)
out=$tmp/results
submitted=$(OMNIPLAN=$omniplan MAPS="${maps[*]}" PLANNERS=SST RUNS=2 TIME_LIMIT=5 SHARDS=4 \
  OUT=$out bash "$src/benchmarks/slurm/bench.sbatch") || fail "bench.sbatch did not submit"
echo "$submitted"
array_job=$(sed -n 's/^array job \([0-9]*\):.*/\1/p' <<<"$submitted")
merge_job=$(sed -n 's/^merge job \([0-9]*\):.*/\1/p' <<<"$submitted")
[[ -n $array_job && -n $merge_job ]] || fail "bench.sbatch printed no array and merge job ids"

# A client call waits for an unreachable slurmctld for minutes: each one is bounded.
job_state() {
  timeout 20 scontrol show job -o "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2 |
    sort -u | paste -sd, - || true
}

timeout=${MERGE_TIMEOUT:-240} waited=$SECONDS state=""
ended='^(COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|BOOT_FAIL|DEADLINE|PREEMPTED)$'
while ((SECONDS - waited < timeout)); do
  state=$(job_state "$merge_job")
  [[ $state =~ $ended ]] && break
  gone=$(gone_daemons)
  [[ -z $gone ]] || fail "daemons exited while the jobs ran: $gone"
  sleep 1
done
tasks=$(job_state "$array_job")
if [[ $state != COMPLETED || $tasks != COMPLETED ]]; then
  for f in "$out"/slurm/*.out; do
    [[ -f $f ]] || continue
    echo "---- ${f#"$tmp"/}" >&2
    tail -n 20 "$f" >&2
  done
  timeout 20 squeue >&2 || true
  fail "merge job $merge_job: ${state:-no state} (array job $array_job: ${tasks:-no state})" \
    "after $((SECONDS - waited)) s (bound $timeout s)"
fi
echo "array and merge jobs completed in $((SECONDS - waited)) s"

# The database of the merged logs: both maps, 4 runs.
read -r experiments runs < <(python3 -c 'import sqlite3, sys
db = sqlite3.connect(sys.argv[1])
print(*[db.execute(f"select count(*) from {t}").fetchone()[0] for t in ("experiments", "runs")])' \
  "$out/bench.db") || fail "no readable $out/bench.db"
[[ $experiments == 2 && $runs == 4 ]] ||
  fail "bench.db holds $experiments experiments and $runs runs, expected 2 and 4"
for map in open_field corridor; do
  [[ -s $out/merged.$map.svg ]] || fail "no plot merged.$map.svg"
done

# The same benchmark in one process, unsharded.
mkdir "$tmp/single"
(cd "$tmp/single" && "$omniplan" bench "${maps[@]}" "${settings[@]}" --jobs 2 --out single.log \
  >/dev/null 2>single.err) || {
  cat "$tmp/single/single.err" >&2
  fail "the single-process omniplan bench failed"
}
for map in open_field corridor; do
  python3 "$src/tests/slurm/compare_bench_logs.py" "$out/merged.$map.log" \
    "$tmp/single/single.$map.log" || fail "merged.$map.log differs from the single-process run"
done
