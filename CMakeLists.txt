cmake_minimum_required(VERSION 3.20)
project(omniplan VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(OMNIPLAN_WERROR "Treat warnings as errors" OFF)
option(OMNIPLAN_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(OMNIPLAN_BUILD_TESTS "Build the tests" ON)
option(OMNIPLAN_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(OMNIPLAN_FUZZ "Build the libFuzzer targets of the loaders (clang; tests/fuzz/)" OFF)
option(OMNIPLAN_PYTHON "Build the Python module (planner/python/; needs pybind11 and NumPy)" ON)
if(OMNIPLAN_PYTHON)
  # The static libraries are linked into the Python extension, a shared object.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

add_library(omniplan_warnings INTERFACE)
target_compile_options(omniplan_warnings INTERFACE -Wall -Wextra -Wpedantic
                       $<$<BOOL:${OMNIPLAN_WERROR}>:-Werror>)
if(OMNIPLAN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "OMNIPLAN_FUZZ needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(OMNIPLAN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Boost 1.71 REQUIRED)
find_package(ompl REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)  # number formatting (fmt::format) in the sources, never in headers
find_package(PNG REQUIRED)  # occupancy-grid images (omniplan::core, privately)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

include(GNUInstallDirs)
# The shipped maps and vehicles, where the programs look for them: share/omniplan/maps next to
# their bin folder. The build tree gets a copy at every build (installed: the same relative place).
add_custom_target(omniplan_data ALL
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/maps
          ${PROJECT_BINARY_DIR}/share/omniplan/maps)
add_subdirectory(dynamics)
add_subdirectory(constraints)
add_subdirectory(planner)

if(OMNIPLAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(OMNIPLAN_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(OMNIPLAN_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# Installation with an exported CMake package: find_package(omniplan) gives omniplan::dynamics,
# ::constraints, ::core, ::profile and ::report, none of which needs OMPL or Ipopt, and
# omniplan::planner (the whole plan job: planTrajectory) with ::kinodynamic and ::collocation,
# which link OMPL and Ipopt privately (their headers include neither; the package config finds
# both for the link). omniplan::ipopt_clock is the program's cheap clock for Ipopt's timers
# (docs/planning.md "Ipopt's timers"), an object library a program opts into.
include(CMakePackageConfigHelpers)
install(TARGETS omniplan_dynamics omniplan_constraints omniplan_core omniplan_profile
                omniplan_report omniplan_kinodynamic omniplan_collocation omniplan_planner
                omniplan_ipopt_clock omniplan_warnings EXPORT omniplanTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        OBJECTS DESTINATION ${CMAKE_INSTALL_LIBDIR}/omniplan-objects
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY dynamics/include/ constraints/include/ planner/core/include/
                  planner/profile/include/ planner/report/include/
                  planner/kinodynamic/include/ planner/collocation/include/
                  planner/pipeline/include/
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT omniplanTargets NAMESPACE omniplan:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/omniplan)
configure_package_config_file(cmake/omniplanConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/omniplanConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/omniplan)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/omniplanConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/omniplanConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/omniplanConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/omniplan)
install(DIRECTORY maps/ DESTINATION ${CMAKE_INSTALL_DATADIR}/omniplan/maps PATTERN tools EXCLUDE)
