# Whether the Python module (python/) can be built: pybind11 and the Python 3 headers, both Debian
# packages (pybind11-dev, python3-dev via python3-pybind11). Sets BEDMIX_PYTHON_BUILD. Without them
# the rest of bedmix builds as before and this says what to install; it never fails the build.
set(BEDMIX_PYTHON_BUILD OFF)
if(BEDMIX_SANITIZE)
  # An ASan-instrumented extension loads only into an interpreter started with the ASan runtime
  # preloaded (LD_PRELOAD=libasan.so), which CTest's plain python3 is not.
  message(STATUS "bedmix: Python module skipped in the sanitizer build (ASan inside python3 needs LD_PRELOAD); "
                 "the release build builds and tests it")
  return()
endif()
# The Debian packages install into Debian's interpreter; a python3 that comes first on PATH
# (pyenv, a venv) would not see them. Prefer /usr/bin/python3 when it has numpy, unless one was given.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  execute_process(COMMAND /usr/bin/python3 -c "import numpy" RESULT_VARIABLE bedmix_system_numpy_missing OUTPUT_QUIET ERROR_QUIET)
  if(NOT bedmix_system_numpy_missing)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter of the Python module and its tests")
  endif()
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND AND Python3_Development.Module_FOUND)
  set(PYBIND11_FINDPYTHON ON)  # use the Python3 found above, through CMake's FindPython
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT (Python3_Development.Module_FOUND AND pybind11_FOUND))
  message(WARNING "bedmix: Python module skipped: pybind11 or the Python 3 headers are missing. "
                  "Install the Debian packages pybind11-dev python3-pybind11 python3-dev python3-numpy "
                  "(bash scripts/setup.sh does) and configure again.")
  return()
endif()
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy" RESULT_VARIABLE bedmix_numpy_missing OUTPUT_QUIET ERROR_QUIET)
if(bedmix_numpy_missing)
  message(WARNING "bedmix: Python module skipped: numpy is missing for ${Python3_EXECUTABLE}. "
                  "Install the Debian package python3-numpy (bash scripts/setup.sh does) and configure again.")
  return()
endif()
set(BEDMIX_PYTHON_BUILD ON)
# The component libraries are static and linked into the module, a shared object: they must be
# position-independent. No semantic interposition keeps the calls inside a library as inlinable as
# in the non-PIC build, so the CLI is not slowed by this.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
add_compile_options(-fno-semantic-interposition)
message(STATUS "bedmix: Python module enabled (pybind11 ${pybind11_VERSION}, Python ${Python3_VERSION})")
