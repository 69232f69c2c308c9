# Tests mirror src/: tests/<component>/ tests src/<component>/. Labels: `unit` (fast, exact),
# `verify` (physics against analytic or published answers), `fuzz` (randomised bad input).
include(GoogleTest)
foreach(component core config io mixing closures dem fluid dpm tfm sim cli scripts python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()
