file(GLOB dynamics_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(omniplan_dynamics ${dynamics_sources})
add_library(omniplan::dynamics ALIAS omniplan_dynamics)
set_target_properties(omniplan_dynamics PROPERTIES EXPORT_NAME dynamics)
target_include_directories(omniplan_dynamics PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(omniplan_dynamics PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Boost::boost
                      PRIVATE omniplan_warnings)
