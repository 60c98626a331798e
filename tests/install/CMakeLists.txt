# Installs the project into a scratch prefix and builds consumers with find_package(omniplan): a
# dynamics one, a profile one (no OMPL, no Ipopt), and examples/cpp (the whole plan job, copied out
# of the source tree first), then checks that nothing installed points into the source or build
# tree.
add_test(NAME install.find_package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
    -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DPROFILE_CONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/profile_consumer
    -DEXAMPLE_DIR=${PROJECT_SOURCE_DIR}/examples/cpp
    -DPATH_FILE=${PROJECT_SOURCE_DIR}/maps/paths/s_curve.json
    -DVEHICLE=${PROJECT_SOURCE_DIR}/maps/vehicles/paper_symmetric.json
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(install.find_package_consumer PROPERTIES TIMEOUT 900)
