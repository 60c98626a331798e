# The Python module's tests (pytest, docs/python.md): against the module in build/python and the
# omniplan program of the same build: the API, plan and tracking tests; the program-vs-module
# trajectory comparison in two halves, so that `ctest -j2` runs them side by side; the example.
set(pytest ${OMNIPLAN_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider)
set(python_env PYTHONPATH=${PROJECT_BINARY_DIR}/python OMNIPLAN_CLI=$<TARGET_FILE:omniplan>)
add_test(NAME python.api
         COMMAND ${pytest} . --ignore=test_cli_equality.py
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
foreach(shard 1 2)
  add_test(NAME python.plan_equals_cli_${shard}
           COMMAND ${pytest} test_cli_equality.py WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  # COST: the longest entries start first, so that the short tests fill the other core beside
  # them (on a fresh build CTest has no timings and would start them last).
  set_tests_properties(python.plan_equals_cli_${shard} PROPERTIES
                       ENVIRONMENT "${python_env};OMNIPLAN_EQUALITY_SHARD=${shard}" TIMEOUT 900
                       COST 1000)
endforeach()
# The API tests install the build into a temporary prefix once (the installed package's maps).
set_tests_properties(python.api PROPERTIES TIMEOUT 900 ENVIRONMENT
  "${python_env};OMNIPLAN_BUILD_DIR=${PROJECT_BINARY_DIR};OMNIPLAN_CMAKE=${CMAKE_COMMAND}")
# The example: plans, tracks a heavier vehicle and writes its PNG (examples/python/); a PNG of an
# earlier run is removed first.
set(example_png ${CMAKE_CURRENT_BINARY_DIR}/plan_and_track.png)
add_test(NAME python.example_plan_and_track
         COMMAND sh -c "rm -f \"$2\" && \"$0\" \"$1\" \"$2\" && test -s \"$2\""
                 ${OMNIPLAN_PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/plan_and_track.py
                 ${example_png})
set_tests_properties(python.example_plan_and_track PROPERTIES
                     ENVIRONMENT "${python_env};MPLBACKEND=Agg" TIMEOUT 600)
