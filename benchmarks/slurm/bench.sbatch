#!/usr/bin/env bash
# `omniplan bench` on a Slurm cluster (benchmarks/slurm/README.md): a job array whose task I runs
# shard I/N of the benchmark, then a merge job (afterok on the array) that writes the merged logs,
# their plots and tables, and the SQLite database.
#
# On the login node, from anywhere on the shared filesystem:
#   MAPS="maps/corridor.json maps/open_field.json" PLANNERS=SST RUNS=10 TIME_LIMIT=10 SHARDS=8 \
#     OUT=results/run1 bash benchmarks/slurm/bench.sbatch [sbatch options, e.g. -p short -c 2]
#   bash benchmarks/slurm/bench.sbatch rerun OUT TASKS [sbatch options]   # TASKS: "3" or "2,5"
# Slurm runs it as `bench.sbatch task OUT` (array task) and `bench.sbatch merge OUT`.
#
# Settings (environment; saved in OUT/settings.sh, which the jobs and `rerun` read):
#   OMNIPLAN    the program                          default: omniplan on PATH
#   MAPS        map files or shipped map names, separated by spaces (globs are expanded); required
#   PLANNERS    comma-separated planners             default: SST,RRT,KPIECE1,EST,PDST
#   RUNS        seeds 1..RUNS per map and planner    default: 10
#   TIME_LIMIT  planner time limit per run [s]       default: 10
#   SHARDS      array tasks N                        default: 10 (at most the number of runs)
#   OUT         results folder (new or empty)        default: ./bench-<date>-<time>
#   PLAN_ARGS   extra `omniplan plan` arguments      default: none
# Each task runs `--jobs $SLURM_CPUS_PER_TASK` runs at once (sbatch -c; 1 without it).
#
# The #SBATCH lines are defaults; options given on the command line override them.
#SBATCH --job-name=omniplan-bench
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -euo pipefail

die() {
  echo "bench.sbatch: $*" >&2
  exit 2
}

# ---------------------------------------------------------------- settings

# Checks the settings, makes paths absolute (the jobs may start in another folder) and writes
# them to OUT/settings.sh, quoted, for the jobs.
save_settings() {
  local out=$1
  [[ -n ${MAPS:-} ]] || die "MAPS: no maps given (e.g. MAPS=\"maps/corridor.json pillar\")"
  local omniplan=${OMNIPLAN:-omniplan}
  omniplan=$(command -v -- "$omniplan") || die "OMNIPLAN: no program '${OMNIPLAN:-omniplan}'"
  [[ $omniplan == /* ]] || omniplan=$(realpath -- "$omniplan")
  "$omniplan" --version >/dev/null 2>&1 || die "OMNIPLAN: '$omniplan' does not run"
  local planners=${PLANNERS:-SST,RRT,KPIECE1,EST,PDST} runs=${RUNS:-10}
  local time_limit=${TIME_LIMIT:-10} plan_args=${PLAN_ARGS:-}
  [[ $planners =~ ^[A-Za-z0-9]+(,[A-Za-z0-9]+)*$ ]] ||
    die "PLANNERS: need comma-separated planner names, got '$planners'"
  [[ $runs =~ ^[1-9][0-9]*$ ]] || die "RUNS: need a positive integer, got '$runs'"
  [[ $time_limit =~ ^([0-9]+\.?[0-9]*|\.[0-9]+)$ && ! $time_limit =~ ^[0.]+$ ]] ||
    die "TIME_LIMIT: need a positive number of seconds, got '$time_limit'"
  # Word splitting and globbing on purpose: MAPS="maps/*.json" names every map there.
  local maps=() word
  # shellcheck disable=SC2206
  local words=($MAPS)
  for word in "${words[@]}"; do
    if [[ -f $word ]]; then
      maps+=("$(realpath -- "$word")")
    elif [[ $word == */* || $word == *[*?[]* ]]; then
      die "MAPS: no map file '$word'"
    else
      maps+=("$word")  # a shipped map name, resolved by omniplan
    fi
  done
  local planner_list
  IFS=, read -ra planner_list <<<"$planners"
  local total=$((${#maps[@]} * ${#planner_list[@]} * runs))
  local shards=${SHARDS:-}
  if [[ -z $shards ]]; then
    shards=$((total < 10 ? total : 10))
  else
    [[ $shards =~ ^[1-9][0-9]*$ ]] || die "SHARDS: need a positive integer, got '$shards'"
    ((shards <= total)) || die "SHARDS: $shards shards for only $total runs"
  fi
  mkdir -p -- "$out" || die "OUT: cannot create '$out'"
  {
    echo "# omniplan bench on Slurm: written by bench.sbatch, read by its jobs"
    printf 'OMNIPLAN=%q\n' "$omniplan"
    printf 'MAPS_LIST=(%s)\n' "$(printf '%q ' "${maps[@]}")"
    printf 'PLANNERS=%q\nRUNS=%q\nTIME_LIMIT=%q\nSHARDS=%q\nPLAN_ARGS=%q\nTOTAL_RUNS=%q\n' \
      "$planners" "$runs" "$time_limit" "$shards" "$plan_args" "$total"
  } >"$out/settings.sh"
}

load_settings() {
  local out=$1
  [[ -f $out/settings.sh ]] ||
    die "no $out/settings.sh (is the results folder on a filesystem this node shares?)"
  # shellcheck source=/dev/null
  source "$out/settings.sh"
}

# The shard logs of shard I: bench.log with one map, bench.<map>.log with several.
shard_logs() {
  compgen -G "$1/shard-$2/bench*.log" || true
}

# ---------------------------------------------------------------- submitting

# The sbatch options given: checked before anything is written.
check_sbatch() {
  command -v sbatch >/dev/null || die "no sbatch on PATH (run this on the cluster's login node)"
  local arg
  for arg in "$@"; do
    if [[ $arg == --array* || $arg == -a* || $arg == --dependency* || $arg == -d* ]]; then
      die "$arg: the array and the dependency are set by bench.sbatch (SHARDS, rerun)"
    fi
  done
}

# submit OUT ARRAY_SPEC SBATCH_OPTION...: the array (tasks ARRAY_SPEC) and the merge job after it.
submit() {
  local out=$1 array=$2
  shift 2
  local script
  script=$(realpath -- "${BASH_SOURCE[0]}")
  mkdir -p "$out/slurm"
  local array_job merge_job
  array_job=$(sbatch --parsable --array="$array" -o "$out/slurm/task-%A_%a.out" "$@" \
    "$script" task "$out") || die "sbatch refused the array (its message is above)"
  array_job=${array_job%%;*}
  # --kill-on-invalid-dep: when a task fails, the merge job is cancelled instead of pending.
  merge_job=$(sbatch --parsable --job-name=omniplan-bench-merge --dependency="afterok:$array_job" \
    --kill-on-invalid-dep=yes -o "$out/slurm/merge-%j.out" "$@" "$script" merge "$out") ||
    die "sbatch refused the merge job (its message is above; array job $array_job is queued)"
  merge_job=${merge_job%%;*}
  local per_task=$(((TOTAL_RUNS + SHARDS - 1) / SHARDS))
  echo "benchmark: $TOTAL_RUNS runs (maps: ${#MAPS_LIST[@]}, planners: $PLANNERS, seeds 1..$RUNS;" \
    "time limit $TIME_LIMIT s + refinement each) in $SHARDS shards of at most $per_task"
  echo "array job $array_job: tasks $array, task I runs shard I/$SHARDS into $out/shard-I/"
  echo "merge job $merge_job: after every task succeeds, writes $out/merged*.log," \
    "$out/merged.*.svg, $out/tables.md and $out/bench.db"
  echo "job output: $out/slurm/; settings: $out/settings.sh"
}

submit_new() {
  # `sbatch bench.sbatch` without a mode: Slurm runs its copy named slurm_script.
  [[ -z ${SLURM_JOB_ID:-} || $(basename -- "$0") != slurm_script ]] ||
    die "run 'bash bench.sbatch' on the login node; it submits itself (sbatch alone runs nothing)"
  check_sbatch "$@"
  local out=${OUT:-bench-$(date +%Y%m%d-%H%M%S)}
  if [[ -e $out ]]; then
    [[ -d $out ]] || die "OUT: '$out' is not a folder"
    [[ -z $(ls -A -- "$out") ]] ||
      die "OUT: '$out' is not empty (choose a new folder; 'rerun' re-runs shards of it)"
  fi
  out=$(realpath -m -- "$out")
  save_settings "$out"
  load_settings "$out"
  submit "$out" "1-$SHARDS" "$@"
}

submit_rerun() {
  (($# >= 2)) || die "usage: bash bench.sbatch rerun OUT TASKS [sbatch options]"
  local out tasks=$2
  out=$(realpath -- "$1") || die "rerun: no results folder '$1'"
  shift 2
  check_sbatch "$@"
  load_settings "$out"
  [[ $tasks =~ ^[0-9]+(-[0-9]+)?(,[0-9]+(-[0-9]+)?)*$ ]] ||
    die "rerun: TASKS must be like 3, 2,5 or 4-6, got '$tasks'"
  local n
  for n in ${tasks//[,-]/ }; do
    ((n >= 1 && n <= SHARDS)) || die "rerun: task $n is not one of 1..$SHARDS"
  done
  submit "$out" "$tasks" "$@"
}

# ---------------------------------------------------------------- the jobs

run_task() {
  local out=$1 shard=${SLURM_ARRAY_TASK_ID:-}
  [[ -n $shard ]] || die "task: not an array task (no SLURM_ARRAY_TASK_ID)"
  load_settings "$out"
  local dir=$out/shard-$shard
  mkdir -p "$dir"
  # A re-run starts clean: no logs of an earlier attempt are merged.
  rm -f "$dir"/bench*.log "$dir"/bench*.svg
  local args=(bench "${MAPS_LIST[@]}" --planners "$PLANNERS" --runs "$RUNS"
    --time-limit "$TIME_LIMIT" --jobs "${SLURM_CPUS_PER_TASK:-1}" --shard "$shard/$SHARDS"
    --out "$dir/bench.log")
  [[ -z $PLAN_ARGS ]] || args+=(--plan-args "$PLAN_ARGS")
  echo "shard $shard/$SHARDS on $(hostname): $(printf '%q ' "$OMNIPLAN" "${args[@]}")"
  cd "$dir"
  "$OMNIPLAN" "${args[@]}" >"$dir/tables.md"
}

run_merge() {
  local out=$1 shard logs=() missing=() found
  load_settings "$out"
  for ((shard = 1; shard <= SHARDS; shard++)); do
    mapfile -t found < <(shard_logs "$out" "$shard")
    ((${#found[@]})) || missing+=("$shard")
    logs+=("${found[@]}")
  done
  if ((${#missing[@]})); then
    local list
    list=$(IFS=, && echo "${missing[*]}")
    echo "merge: no logs for shard(s) $list; re-run them: bash bench.sbatch rerun $out $list" >&2
    exit 1
  fi
  cd "$out"
  rm -f merged*.log merged*.svg bench.db
  "$OMNIPLAN" bench --merge "${logs[@]}" --out "$out/merged.log" >"$out/tables.md"
  local merged
  merged=("$out/merged.log")  # one map; with several, one log per map
  ((${#MAPS_LIST[@]} == 1)) || merged=("$out"/merged.*.log)
  command -v ompl_benchmark_statistics >/dev/null || {
    echo "merge: no ompl_benchmark_statistics on $(hostname) (Debian: ompl-demos): merged logs" \
      "written, no bench.db" >&2
    exit 1
  }
  ompl_benchmark_statistics "${merged[@]}" -d "$out/bench.db"
  # Every run once: the shards together are the whole benchmark.
  local count
  count=$(python3 -c 'import sqlite3, sys
print(sqlite3.connect(sys.argv[1]).execute("select count(*) from runs").fetchone()[0])' \
    "$out/bench.db")
  ((count == TOTAL_RUNS)) || {
    echo "merge: bench.db has $count runs, expected $TOTAL_RUNS" >&2
    exit 1
  }
  echo "merged $count runs of $SHARDS shards: ${merged[*]}, $out/bench.db, tables in $out/tables.md"
  cat "$out/tables.md"
}

case ${1:-} in
  task) run_task "${2:?task OUT}" ;;
  merge) run_merge "${2:?merge OUT}" ;;
  rerun) shift && submit_rerun "$@" ;;
  *) submit_new "$@" ;;
esac
