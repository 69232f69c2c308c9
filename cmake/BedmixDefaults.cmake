# Compiler settings shared by every bedmix target: warnings, optimisation, sanitizers.
add_library(bedmix_defaults INTERFACE)
target_compile_options(bedmix_defaults INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Woverloaded-virtual -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough
  -Wmisleading-indentation -Wduplicated-cond -Wlogical-op)
if(BEDMIX_WERROR)
  target_compile_options(bedmix_defaults INTERFACE -Werror)
endif()
if(BEDMIX_NATIVE)
  target_compile_options(bedmix_defaults INTERFACE -march=native)
endif()
if(BEDMIX_SANITIZE)
  target_compile_options(bedmix_defaults INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined)
  target_link_options(bedmix_defaults INTERFACE -fsanitize=address,undefined)
endif()

# bedmix_component(NAME SOURCES... DEPENDS libs...)
# A static library per physics component (src/<name>), with src/ as its include root so that
# an include names the component it comes from: #include "mixing/lacey.hpp".
function(bedmix_component name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPENDS" ${ARGN})
  add_library(bedmix_${name} STATIC ${ARG_SOURCES})
  add_library(bedmix::${name} ALIAS bedmix_${name})
  target_include_directories(bedmix_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(bedmix_${name} PUBLIC bedmix_defaults ${ARG_DEPENDS})
endfunction()

# bedmix_test(NAME SOURCES... DEPENDS libs... LABELS label)
# A GoogleTest executable registered with CTest, test by test, under one label (a list would be
# split by gtest_discover_tests' PROPERTIES).
function(bedmix_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPENDS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPENDS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE BEDMIX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT 600)
endfunction()

# bedmix_globbed_component(NAME DEPENDS libs...)
# A component whose sources are every .cpp in its folder and its subfolders (src/fluid/linear/)
# (CONFIGURE_DEPENDS re-globs on build), so that adding a file needs no edit of a shared list.
function(bedmix_globbed_component name)
  cmake_parse_arguments(ARG "" "" "DEPENDS" ${ARGN})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(sources)
    bedmix_component(${name} SOURCES ${sources} DEPENDS ${ARG_DEPENDS})
  else()  # headers only, so far
    add_library(bedmix_${name} INTERFACE)
    add_library(bedmix::${name} ALIAS bedmix_${name})
    target_include_directories(bedmix_${name} INTERFACE ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(bedmix_${name} INTERFACE bedmix_defaults ${ARG_DEPENDS})
  endif()
endfunction()

# bedmix_globbed_tests(COMPONENT DEPENDS libs...)
# tests/<component>/test_*.cpp    -> test_<component>         label unit (subfolders too, as src/fluid/linear/)
# tests/<component>/verify_*.cpp  -> test_<component>_verify  label verify (physics checks)
# tests/<component>/slow_*.cpp    -> test_<component>_slow    label slow (long validations: not in the
#                                                             default test run; scripts/validate.sh runs them)
# tests/<component>/fuzz_*.cpp    -> test_<component>_fuzz    label fuzz
# Shared test helpers live in tests/support/ (header-only).
function(bedmix_globbed_tests component)
  cmake_parse_arguments(ARG "" "" "DEPENDS" ${ARGN})
  foreach(kind test verify slow fuzz)
    file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${kind}_*.cpp)
    if(sources)
      if(kind STREQUAL test)
        set(exe test_${component})
        set(labels unit)
      elseif(kind STREQUAL slow)
        set(exe test_${component}_slow)
        set(labels slow)
      else()
        set(exe test_${component}_${kind})
        set(labels ${kind})
      endif()
      bedmix_test(${exe} SOURCES ${sources} DEPENDS ${ARG_DEPENDS} LABELS ${labels})
      target_include_directories(${exe} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
    endif()
  endforeach()
endfunction()
