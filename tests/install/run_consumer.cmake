# build_consumer(<name> <source dir> <build dir>): configures and builds a consumer on the
# installed prefix, or fails the test naming it.
function(build_consumer name source build)
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${source} -B ${build}
                  -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release
                  RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${name} configure failed: ${rc}")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} --build ${build} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${name} build failed: ${rc}")
  endif()
endfunction()

file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR}/empty)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${WORK_DIR}/prefix
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "install failed: ${rc}")
endif()
build_consumer("consumer" ${CONSUMER_DIR} ${WORK_DIR}/build)
execute_process(COMMAND ${WORK_DIR}/build/consumer ${VEHICLE} RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message(STATUS "consumer printed: ${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "consumer failed: ${rc}")
endif()
# Expect m g / 3 = 9.81 N per wheel for the symmetric vehicle.
if(NOT out MATCHES "^9\\.810000 9\\.810000 9\\.810000")
  message(FATAL_ERROR "unexpected static reactions: ${out}")
endif()

# A consumer of omniplan::profile alone: it builds, runs, and its link line has neither OMPL nor
# Ipopt (the profile stage needs neither).
build_consumer("profile consumer" ${PROFILE_CONSUMER_DIR} ${WORK_DIR}/build_profile)
file(GLOB_RECURSE link_files ${WORK_DIR}/build_profile/*link.txt)
if(NOT link_files)
  message(FATAL_ERROR "profile consumer: no link.txt to inspect")
endif()
foreach(f ${link_files})
  file(READ ${f} link_line)
  string(TOLOWER "${link_line}" link_line)
  if(link_line MATCHES "ompl|ipopt")
    message(FATAL_ERROR "the omniplan::profile consumer links OMPL or Ipopt: ${link_line}")
  endif()
endforeach()
execute_process(COMMAND ${WORK_DIR}/build_profile/profile_consumer ${PATH_FILE}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message(STATUS "profile consumer printed: ${out}")
if(NOT rc EQUAL 0 OR NOT out MATCHES "^[0-9]+\\.[0-9]+")
  message(FATAL_ERROR "profile consumer failed: ${rc} ${out}")
endif()
execute_process(COMMAND ldd ${WORK_DIR}/build_profile/profile_consumer OUTPUT_VARIABLE libs)
if(libs MATCHES "ompl|ipopt")
  message(FATAL_ERROR "profile_consumer loads OMPL or Ipopt: ${libs}")
endif()

# The installed program finds its default map under <prefix>/share/omniplan/maps, from another
# working directory, with the source tree out of reach (OMNIPLAN_MAP_DIR unset).
execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=OMNIPLAN_MAP_DIR
                ${WORK_DIR}/prefix/bin/omniplan plan --no-refine --max-iterations 2000
                --time-limit 60 --out ${WORK_DIR}/run/t.json --report "" --quiet --json
                WORKING_DIRECTORY ${WORK_DIR}/empty
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT out MATCHES "\"map_file\": \"${WORK_DIR}/prefix/share/omniplan/maps/slalom.json\"")
  message(FATAL_ERROR "installed omniplan did not plan on its own slalom map: ${rc} ${out} ${err}")
endif()

# Nothing installed names the source or the build tree: the package works with both moved away.
file(GLOB_RECURSE installed_text ${WORK_DIR}/prefix/lib/cmake/* ${WORK_DIR}/prefix/include/*)
foreach(f ${installed_text})
  file(READ ${f} text)
  foreach(tree ${SOURCE_DIR} ${BINARY_DIR})
    string(FIND "${text}" "${tree}/" at)
    if(NOT at EQUAL -1)
      message(FATAL_ERROR "${f} names ${tree}")
    endif()
  endforeach()
endforeach()

# examples/cpp against the installed package, from a copy outside the source tree: plans the
# installed robust open_field map with planTrajectory, writes the file, tracks it at 100 Hz with
# a vehicle 10 % heavier (its exit is 0 only when every wheel stays on the ground).
file(COPY ${EXAMPLE_DIR}/ DESTINATION ${WORK_DIR}/example_src)
build_consumer("example" ${WORK_DIR}/example_src ${WORK_DIR}/build_example)
execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=OMNIPLAN_MAP_DIR
                ${WORK_DIR}/build_example/plan_and_track
                ${WORK_DIR}/prefix/share/omniplan/maps/robust/open_field.json ${WORK_DIR}/run/example.json
                WORKING_DIRECTORY ${WORK_DIR}/empty
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "example printed: ${out}${err}")
if(NOT rc EQUAL 0 OR NOT out MATCHES "plan: open_field_robust, refined")
  message(FATAL_ERROR "the installed example failed: ${rc}")
endif()
file(READ ${WORK_DIR}/run/example.json written)
string(JSON passed GET "${written}" verification passed)
if(NOT passed)
  message(FATAL_ERROR "the example's trajectory file is not verified")
endif()
