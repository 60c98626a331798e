file(GLOB constraint_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(omniplan_constraints ${constraint_sources})
add_library(omniplan::constraints ALIAS omniplan_constraints)
set_target_properties(omniplan_constraints PROPERTIES EXPORT_NAME constraints LINKER_LANGUAGE CXX)
target_include_directories(omniplan_constraints PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(omniplan_constraints PUBLIC omniplan::dynamics PRIVATE fmt::fmt omniplan_warnings)
