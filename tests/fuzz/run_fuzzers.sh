#!/usr/bin/env bash
# tests/fuzz/run_fuzzers.sh [LIBFUZZER_OPTION...]: builds the loaders' libFuzzer targets with
# clang-14 (ASan + UBSan) in build-fuzz/ and runs each on a seed corpus made from the shipped files,
# with the key dictionary. Default: -max_total_time=60 each. Exit 0 only when no target found
# anything. Example, a million inputs each: tests/fuzz/run_fuzzers.sh -runs=1000000
# FUZZ_TARGETS="map path" runs only those; FUZZ_TIMEOUT (s per input, default 10; libFuzzer counts
# wall-clock time, so a run niced on a loaded machine needs more, e.g. 60); the build compiles only what the loaders link
# (dynamics, constraints, core, profile and the bench log reader), never the OMPL/Ipopt stages.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$PWD
options=("$@")
((${#options[@]})) || options=(-max_total_time=60)
read -r -a targets <<< "${FUZZ_TARGETS:-vehicle map scenario path trajectory bench_log occupancy_grid}"
launcher=()
command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++-14 \
  -DOMNIPLAN_FUZZ=ON -DOMNIPLAN_WERROR=ON -DOMNIPLAN_BUILD_TESTS=OFF \
  -DOMNIPLAN_BUILD_BENCHMARKS=OFF -DOMNIPLAN_PYTHON=OFF "${launcher[@]}" > /dev/null
cmake --build build-fuzz -j2 --target omniplan_fuzzers

seed() {  # seed TARGET FILES...: a fresh corpus folder of copies (libFuzzer adds to it)
  local dir=build-fuzz/corpus/$1; shift
  rm -rf "$dir"; mkdir -p "$dir"
  local f
  for f in "$@"; do [[ -f $f ]] && cp "$f" "$dir/$(echo "$f" | tr / _)"; done
}
seed vehicle maps/vehicles/*.json tests/dynamics/data/*.json
seed map maps/*.json tests/planner/data/*.json tests/planner/data/bad_maps/*.json
seed scenario benchmarks/paper/*.json
seed path maps/paths/*.json
seed trajectory tests/fuzz/seeds/*.json
seed bench_log benchmarks/results/*.log
seed occupancy_grid tests/fuzz/seeds/grid/*.bin  # YAML, a NUL byte, the image (make_grid_seeds.py)

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
failed=()
for target in "${targets[@]}"; do
  echo "== fuzz_$target ${options[*]}"
  started=$SECONDS
  dict=()
  [[ $target != bench_log ]] && dict=(-dict="$root/tests/fuzz/omniplan.dict")
  [[ $target == occupancy_grid ]] && dict=(-dict="$root/tests/fuzz/grid.dict")
  if ! (cd build-fuzz && "./tests/fuzz/fuzz_$target" "corpus/$target" "${dict[@]}" \
          -max_len=16384 -timeout="${FUZZ_TIMEOUT:-10}" -rss_limit_mb=2048 -print_final_stats=1 \
          -artifact_prefix="$root/build-fuzz/crash-$target-" "${options[@]}" \
          > "$root/build-fuzz/fuzz_$target.log" 2>&1); then
    failed+=("$target")
    tail -40 "build-fuzz/fuzz_$target.log"
  fi
  grep -E "^stat::number_of_executed_units|^Done [0-9]+ runs" "build-fuzz/fuzz_$target.log" || true
  echo "fuzz_$target: $((SECONDS - started)) s"
done
if ((${#failed[@]})); then
  echo "fuzzing found problems in: ${failed[*]} (inputs in build-fuzz/crash-*)"
  exit 1
fi
echo "fuzzing: no crash, leak, hang or sanitizer report in any target"
