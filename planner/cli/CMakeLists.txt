# The omniplan program: argument parsing and printing only. It stays at build/planner/omniplan.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(omniplan ${cli_sources})
# omniplan::ipopt_clock: the program's getrusage for Ipopt's timers (planner/collocation).
target_link_libraries(omniplan PRIVATE omniplan::core omniplan::kinodynamic omniplan::collocation
                      omniplan::ipopt_clock omniplan::profile omniplan::report omniplan::planner
                      omniplan::bench CLI11::CLI11 fmt::fmt omniplan_warnings)
set_target_properties(omniplan PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/planner)
install(TARGETS omniplan RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
add_dependencies(omniplan omniplan_data)
