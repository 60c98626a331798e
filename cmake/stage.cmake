# omniplan_stage_library(<stage> PUBLIC <deps...> [PRIVATE <deps...>]): the library of one planner
# stage, planner/<stage>/, as omniplan::<stage>. Public headers under include/omniplan/<stage>/;
# headers beside the sources in src/ are the stage's internals (tests reach them through
# omniplan_stage_internal_headers).
function(omniplan_stage_library stage)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  add_library(omniplan_${stage} ${sources})
  add_library(omniplan::${stage} ALIAS omniplan_${stage})
  set_target_properties(omniplan_${stage} PROPERTIES EXPORT_NAME ${stage})
  target_include_directories(omniplan_${stage} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(omniplan_${stage} ${ARGN})
  target_link_libraries(omniplan_${stage} PRIVATE omniplan_warnings)
  set_property(TARGET omniplan_${stage} PROPERTY OMNIPLAN_INTERNAL_INCLUDE_DIR
               ${CMAKE_CURRENT_SOURCE_DIR}/src)
endfunction()
