file(GLOB planner_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(omniplan_planner ${planner_sources})
add_library(omniplan::planner ALIAS omniplan_planner)
set_target_properties(omniplan_planner PROPERTIES EXPORT_NAME planner)
target_include_directories(omniplan_planner PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(omniplan_planner SYSTEM PUBLIC ${OMPL_INCLUDE_DIRS})
target_link_libraries(omniplan_planner PUBLIC omniplan::constraints ${OMPL_LIBRARIES} PkgConfig::IPOPT
                      PRIVATE omniplan_warnings)
target_compile_definitions(omniplan_planner PUBLIC
  OMNIPLAN_DEFAULT_MAP_DIR="${PROJECT_SOURCE_DIR}/maps")

file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(omniplan ${cli_sources})
target_link_libraries(omniplan PRIVATE omniplan::planner CLI11::CLI11 omniplan_warnings)
install(TARGETS omniplan RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
