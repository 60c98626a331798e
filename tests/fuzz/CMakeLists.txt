# libFuzzer targets, one per loader (clang only: -DOMNIPLAN_FUZZ=ON with CMAKE_CXX_COMPILER=clang++-14).
# tests/fuzz/run_fuzzers.sh builds and runs them with seed corpora made from the shipped files.
# Each target links only the library of its loader, so `--target omniplan_fuzzers` compiles
# dynamics, constraints, core and profile and nothing of the OMPL or Ipopt stages.
set(fuzz_libs_vehicle omniplan::dynamics)
set(fuzz_libs_scenario omniplan::constraints)
set(fuzz_libs_map omniplan::core)
set(fuzz_libs_trajectory omniplan::core)
set(fuzz_libs_path omniplan::profile)
# The occupancy-grid loader; zlib recomputes the CRCs of a fuzzed PNG.
set(fuzz_libs_occupancy_grid omniplan::core ZLIB::ZLIB)
# The bench log reader alone (omniplan::bench would pull in the whole planner): its source,
# the bench header and the installed OMPL (PlannerStatus names).
set(fuzz_libs_bench_log omniplan::core fmt::fmt ${OMPL_LIBRARIES})
add_custom_target(omniplan_fuzzers)
foreach(loader vehicle scenario map trajectory path bench_log occupancy_grid)
  add_executable(fuzz_${loader} fuzz_${loader}.cpp)
  target_link_libraries(fuzz_${loader} PRIVATE ${fuzz_libs_${loader}} omniplan_warnings)
  target_link_options(fuzz_${loader} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_${loader} PRIVATE OMNIPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(omniplan_fuzzers fuzz_${loader})
endforeach()
target_sources(fuzz_bench_log PRIVATE ${PROJECT_SOURCE_DIR}/planner/bench/src/bench_log.cpp)
target_include_directories(fuzz_bench_log PRIVATE ${PROJECT_SOURCE_DIR}/planner/bench/include)
target_include_directories(fuzz_bench_log SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
