# The planner, one library per stage; dependencies point one way:
#   core ← profile ← report;  core ← kinodynamic (OMPL);  core ← collocation (Ipopt);
#   all of them ← planner (planner/pipeline: the whole `plan` job) ← bench;
#   planner/cli is the omniplan program; planner/python the Python module (omniplan).
include(${PROJECT_SOURCE_DIR}/cmake/stage.cmake)
add_subdirectory(core)
add_subdirectory(profile)
add_subdirectory(report)
add_subdirectory(kinodynamic)
add_subdirectory(collocation)
add_subdirectory(pipeline)
add_subdirectory(bench)
add_subdirectory(cli)
if(OMNIPLAN_PYTHON)
  add_subdirectory(python)
endif()
