# The Python module's tests (pytest), run from the repository root against the build's
# package (build/<preset>/python) and `radiosity` binary, by the Python the module was
# built for (FindPython in the top CMakeLists.txt). Registered where that Python has
# pytest and NumPy (scripts/install-deps installs both).
execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest, numpy"
  RESULT_VARIABLE RAD_PYTEST_MISSING OUTPUT_QUIET ERROR_QUIET)
if(RAD_PYTEST_MISSING)
  message(STATUS "tests/python: ${Python_EXECUTABLE} has no pytest or numpy; Python.Pytest not registered")
  return()
endif()
add_test(NAME Python.Pytest
  COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(Python.Pytest PROPERTIES TIMEOUT 600
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;RAD_BINARY=$<TARGET_FILE:radiosity>")
