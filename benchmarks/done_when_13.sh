#!/usr/bin/env bash
# Issue 13's "Done when" in one table (benchmarks/README.md "Issue 13: done_when_13.sh"), for an
# idle machine, in under 10 minutes:
#   - `omniplan plan MAP` with default options, seeds 1-5: median end-to-end wall time (the
#     process, outputs written) and the spread (max - min) / min of the refined durations, with
#     how many runs ended refined and verified;
#   - bench_collocation --done-when --quick, seeds 1-10: K = 100 first solve with ldlt and with
#     MUMPS in the same run (medians, ratio), the whole ldlt refinement (median), and Ipopt's
#     finite-difference Jacobian against ours (FD_SEEDS seeds, from the ldlt run's options, CPU
#     seconds, median ratio; ">= x" when an FD solve hit its FD_MAX_CPU limit (Ipopt's
#     max_cpu_time: wall-clock seconds of the solve, ipopt_clock.hpp), a lower bound; FD
#     solves that failed early are counted apart, never as a per-solve ratio).
# Targets: wall <= 3 s, spread <= 2 %, first solve <= 0.5 s and >= 5x MUMPS, whole <= 0.7 s,
# FD >= 20x. Build first with -DOMNIPLAN_BUILD_BENCHMARKS=ON (targets omniplan, bench_collocation).
#
#   benchmarks/done_when_13.sh            # from the repository root
#   MAPS="pillar slalom" PLAN_SEEDS="1 2" SEEDS=3 FD_SEEDS=1 benchmarks/done_when_13.sh
set -euo pipefail
cd "$(dirname "$0")/.."
OMNIPLAN=${OMNIPLAN:-build/planner/omniplan}
BENCH=${BENCH:-build/benchmarks/bench_collocation}
MAPS=${MAPS:-open_field pillar slalom corridor cluttered hairpin}
PLAN_SEEDS=${PLAN_SEEDS:-1 2 3 4 5}
SEEDS=${SEEDS:-10}
FD_SEEDS=${FD_SEEDS:-1}
FD_MAX_CPU=${FD_MAX_CPU:-60}
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
for map in $MAPS; do
  for seed in $PLAN_SEEDS; do
    start=$(date +%s.%N)
    "$OMNIPLAN" plan "$map" --seed "$seed" --json --quiet --out "$scratch/t.json" \
      --report "$scratch/r.svg" >"$scratch/plan_${map}_${seed}.json" 2>/dev/null || true
    end=$(date +%s.%N)
    echo "$map $seed $start $end" >>"$scratch/walls"
    echo "plan $map --seed $seed: $(echo "$end - $start" | bc) s"
  done
done
maps_csv=$(echo $MAPS | tr ' ' ',')
"$BENCH" --done-when --quick --maps "$maps_csv" --seeds "$SEEDS" --fd-seeds "$FD_SEEDS" \
  --fd-max-cpu "$FD_MAX_CPU" --plan-seeds 0 >"$scratch/bench.txt"
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"

python3 - "$scratch" $MAPS <<'PY'
import json, statistics, sys
scratch, maps = sys.argv[1], sys.argv[2:]
walls = {}
for line in open(f"{scratch}/walls"):
    m, s, a, b = line.split()
    walls.setdefault(m, []).append((s, float(b) - float(a)))
bench = {}  # map -> cells of the first table of bench_collocation --done-when
for line in open(f"{scratch}/bench.txt"):
    cells = [c.strip() for c in line.strip().strip("|").split("|")]
    if line.startswith("| ") and len(cells) == 9 and cells[0] in maps and cells[0] not in bench:
        bench[cells[0]] = cells
print("\n| map | plan wall median [s] (<= 3) | refined T min-max [s] | spread (<= 2 %) | "
      "refined+verified | first solve ldlt [s] (<= 0.5) | MUMPS [s] | MUMPS/ldlt (>= 5) | "
      "whole ldlt [s] (<= 0.7) | FD/ours (>= 20) |")
print("|---|---:|---|---:|---:|---:|---:|---:|---:|---:|")
for m in maps:
    durations, ok = [], 0
    for s, _ in walls.get(m, []):
        try:
            j = json.load(open(f"{scratch}/plan_{m}_{s}.json"))
        except Exception:
            continue
        if j.get("stage") == "refined" and j.get("verification", {}).get("passed"):
            ok += 1
            durations.append(j["duration"])
    wall = statistics.median(w for _, w in walls.get(m, [(0, float("nan"))]))
    spread = (max(durations) - min(durations)) / min(durations) * 100 if durations else float("nan")
    span = f"{min(durations):.3f}-{max(durations):.3f}" if durations else "-"
    b = bench.get(m, ["-"] * 9)
    print(f"| {m} | {wall:.2f} | {span} | {spread:.1f} % | {ok}/{len(walls.get(m, []))} | "
          f"{b[1]} | {b[2]} | {b[3]} | {b[4]} | {b[7]} |")
PY
