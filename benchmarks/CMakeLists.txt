# Each benchmarks/*.cpp is one benchmark program (speed is measured here, never in tests).
file(GLOB benchmark_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(source ${benchmark_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  # omniplan::ipopt_clock: the program's getrusage, so a benchmark times what `omniplan` runs.
  target_link_libraries(${name} PRIVATE omniplan::core omniplan::kinodynamic omniplan::collocation
                        omniplan::ipopt_clock omniplan::profile omniplan::bench omniplan::planner
                        fmt::fmt omniplan_warnings)
  target_compile_definitions(${name} PRIVATE OMNIPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} omniplan_data)
endforeach()
# The nearest-neighbour comparison reaches the kinodynamic stage's private k-d forest, OMPL and
# nanoflann (header-only, only needed here).
find_package(nanoflann REQUIRED)
get_target_property(kinodynamic_internal omniplan_kinodynamic OMNIPLAN_INTERNAL_INCLUDE_DIR)
target_include_directories(bench_nearest_neighbors PRIVATE ${kinodynamic_internal})
target_include_directories(bench_nearest_neighbors SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(bench_nearest_neighbors PRIVATE nanoflann::nanoflann ${OMPL_LIBRARIES})
