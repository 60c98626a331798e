find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(omniplan_catch_main OBJECT catch_main.cpp)
target_link_libraries(omniplan_catch_main PUBLIC Catch2::Catch2)

# One test program per source folder; every *.cpp below tests/<folder>/ belongs to it.
function(omniplan_folder_tests folder)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${folder} ${sources} $<TARGET_OBJECTS:omniplan_catch_main>)
  target_link_libraries(test_${folder} PRIVATE ${ARGN} Catch2::Catch2 omniplan_warnings)
  target_include_directories(test_${folder} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${folder} PRIVATE
    OMNIPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    OMNIPLAN_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/${folder}/data"
    OMNIPLAN_CLI="$<TARGET_FILE:omniplan>")
  add_dependencies(test_${folder} omniplan)
  catch_discover_tests(test_${folder} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                       PROPERTIES TIMEOUT 600)
endfunction()

omniplan_folder_tests(dynamics omniplan::dynamics)
omniplan_folder_tests(constraints omniplan::constraints)
omniplan_folder_tests(planner omniplan::planner)
# test_kkt_factorization.cpp calls the planner's private KKT factorisation (planner/src) directly.
target_include_directories(test_planner PRIVATE ${PROJECT_SOURCE_DIR}/planner/src)

add_subdirectory(install)
