# The Python module `omniplan` (docs/python.md): the extension omniplan._omniplan, its
# __init__.py, type stubs and py.typed, laid out in build/python/omniplan so that
# PYTHONPATH=build/python imports it; `cmake --install` puts the same folder under
# OMNIPLAN_PYTHON_INSTALL_DIR.
# The distribution's interpreter unless one is given (-DPython3_EXECUTABLE=...): its packages are
# what .ci/install-deps installs (python3-numpy, python3-pytest), while an interpreter first on
# PATH (pyenv, conda) usually has neither.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
if(Python3_FOUND)
  find_package(pybind11 CONFIG)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(WARNING "OMNIPLAN_PYTHON is ON but Python 3 (interpreter, headers, NumPy) or pybind11 "
                  "was not found: the Python module and its tests are skipped. Install "
                  "python3-dev python3-numpy pybind11-dev (.ci/install-deps), or configure "
                  "with -DOMNIPLAN_PYTHON=OFF.")
  return()
endif()

set(OMNIPLAN_PYTHON_INSTALL_DIR
    "${CMAKE_INSTALL_LIBDIR}/python3.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where cmake --install puts the omniplan Python package (relative: to the prefix)")
set(package_dir ${PROJECT_BINARY_DIR}/python/omniplan)

# NO_EXTRAS: no link-time optimisation of the module (it doubles its build time for nothing the
# bindings need); hidden visibility as pybind11 recommends.
file(GLOB binding_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(omniplan_python MODULE NO_EXTRAS ${binding_sources})
target_link_libraries(omniplan_python PRIVATE omniplan::planner omniplan::profile fmt::fmt
                      omniplan_warnings)
set_target_properties(omniplan_python PROPERTIES
  OUTPUT_NAME _omniplan
  LIBRARY_OUTPUT_DIRECTORY ${package_dir}
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)

# The pure-Python files beside the extension, copied at every build.
set(package_files __init__.py __init__.pyi py.typed)
set(copied)
foreach(file ${package_files})
  add_custom_command(OUTPUT ${package_dir}/${file}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/omniplan/${file}
            ${package_dir}/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/omniplan/${file})
  list(APPEND copied ${package_dir}/${file})
endforeach()
add_custom_target(omniplan_python_files ALL DEPENDS ${copied})
add_dependencies(omniplan_python omniplan_python_files omniplan_data)

install(TARGETS omniplan_python LIBRARY DESTINATION ${OMNIPLAN_PYTHON_INSTALL_DIR}/omniplan)
list(TRANSFORM package_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/omniplan/)
install(FILES ${package_files} DESTINATION ${OMNIPLAN_PYTHON_INSTALL_DIR}/omniplan)

# For tests/python: the interpreter the module was built for.
set(OMNIPLAN_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "")
