# Each benchmarks/*.cpp is one benchmark program (speed is measured here, never in tests).
file(GLOB benchmark_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(source ${benchmark_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE omniplan::planner omniplan_warnings)
endforeach()
