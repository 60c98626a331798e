find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(omniplan_catch_main OBJECT catch_main.cpp)
target_link_libraries(omniplan_catch_main PUBLIC Catch2::Catch2)

# omniplan_folder_tests(<folder> DATA <data folder> LIBS <targets...>): one test program per
# source folder, test_<folder with / as _>; every *.cpp in tests/<folder>/ belongs to it. A stage's
# internal headers are reachable from its tests (they are not installed).
function(omniplan_folder_tests folder)
  cmake_parse_arguments(arg "" "DATA" "LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT sources)
    return()
  endif()
  string(REPLACE "/" "_" name "test_${folder}")
  if(NOT arg_DATA)
    set(arg_DATA ${folder}/data)
  endif()
  add_executable(${name} ${sources} $<TARGET_OBJECTS:omniplan_catch_main>)
  target_link_libraries(${name} PRIVATE ${arg_LIBS} Catch2::Catch2 omniplan_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  foreach(lib ${arg_LIBS})
    if(TARGET ${lib})
      get_target_property(internal ${lib} OMNIPLAN_INTERNAL_INCLUDE_DIR)
      if(internal)
        target_include_directories(${name} PRIVATE ${internal})
      endif()
    endif()
  endforeach()
  target_compile_definitions(${name} PRIVATE
    OMNIPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    OMNIPLAN_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/${arg_DATA}"
    OMNIPLAN_CLI="$<TARGET_FILE:omniplan>")
  add_dependencies(${name} omniplan omniplan_data)
  catch_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                       PROPERTIES TIMEOUT 600)
  set_property(GLOBAL APPEND PROPERTY omniplan_test_programs $<TARGET_FILE:${name}>)
endfunction()

omniplan_folder_tests(dynamics LIBS omniplan::dynamics)
omniplan_folder_tests(constraints LIBS omniplan::constraints)
set(planner_data planner/data)
# zlib: the grid tests write their PNGs by hand (test_occupancy_grid_io.cpp).
omniplan_folder_tests(planner/core DATA ${planner_data} LIBS omniplan::core ZLIB::ZLIB)
omniplan_folder_tests(planner/profile DATA ${planner_data} LIBS omniplan::profile)
# libpng: the grid layer test decodes the report's embedded image.
omniplan_folder_tests(planner/report DATA ${planner_data} LIBS omniplan::report PNG::PNG)
omniplan_folder_tests(planner/kinodynamic DATA ${planner_data} LIBS omniplan::kinodynamic
                      ${OMPL_LIBRARIES})
target_include_directories(test_planner_kinodynamic SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
# With the program's getrusage (omniplan::ipopt_clock): test_ipopt_clock.cpp needs max_cpu_time
# to count wall-clock seconds.
omniplan_folder_tests(planner/collocation DATA ${planner_data}
                      LIBS omniplan::collocation omniplan::ipopt_clock omniplan::profile
                      PkgConfig::IPOPT)
# Without it: a program that links only omniplan::collocation keeps libc's getrusage.
add_executable(test_libc_getrusage planner/libc_getrusage/test_libc_getrusage.cpp)
target_link_libraries(test_libc_getrusage PRIVATE omniplan::collocation omniplan_warnings)
get_target_property(collocation_internal omniplan_collocation OMNIPLAN_INTERNAL_INCLUDE_DIR)
target_include_directories(test_libc_getrusage PRIVATE ${collocation_internal})
add_test(NAME collocation_without_ipopt_clock_keeps_libc_getrusage COMMAND test_libc_getrusage)
omniplan_folder_tests(planner/pipeline DATA ${planner_data} LIBS omniplan::planner)
omniplan_folder_tests(planner/bench DATA ${planner_data} LIBS omniplan::bench omniplan::planner)
# omniplan::report: svg::textWidth, to measure the report's texts.
omniplan_folder_tests(planner/cli DATA ${planner_data} LIBS omniplan::core omniplan::report)
# The issue-12 findings and the property test through the real program (tests/cli/).
omniplan_folder_tests(cli DATA ${planner_data} LIBS omniplan::core)
# Cross-references in the sources and docs/ (reads the source tree; links no library).
omniplan_folder_tests(docs)
# GCC 12 warns inside std::regex under the sanitizers (a false maybe-uninitialized in libstdc++).
target_compile_options(test_docs PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)

# Every test name must be one that CTest can run (check_test_names.sh says why).
get_property(test_programs GLOBAL PROPERTY omniplan_test_programs)
add_test(NAME test_names_are_ctest_safe
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_test_names.sh ${test_programs})

add_subdirectory(install)
add_subdirectory(slurm)
if(TARGET omniplan_python)
  add_subdirectory(python)
endif()
