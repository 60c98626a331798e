# Each benchmarks/*.cpp is one benchmark program (speed is measured here, never in tests).
file(GLOB benchmark_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(source ${benchmark_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE omniplan::core omniplan::kinodynamic omniplan::collocation
                        omniplan::profile omniplan::bench omniplan_warnings)
  target_compile_definitions(${name} PRIVATE OMNIPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} omniplan_data)
endforeach()
