# The Python module's tests (pytest), against the CLI's own output on the same data, analytic
# cases, zero-copy claims and bad input. Registered only where the module is built (not in the
# sanitizer build: see cmake/BedmixPython.cmake).
if(NOT TARGET bedmix_python)
  message(STATUS "bedmix: Python module tests not registered (the module is not built in this configuration)")
  return()
endif()
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest" RESULT_VARIABLE bedmix_pytest_missing OUTPUT_QUIET ERROR_QUIET)
if(bedmix_pytest_missing)
  message(WARNING "bedmix: pytest is missing for ${Python3_EXECUTABLE}: the Python module tests are not registered "
                  "(install the Debian package python3-pytest; bash scripts/setup.sh does)")
  return()
endif()
add_test(NAME Python.pytest
         COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(Python.pytest PROPERTIES LABELS unit TIMEOUT 600
  ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;BEDMIX_CLI=$<TARGET_FILE:bedmix>;BEDMIX_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg")
