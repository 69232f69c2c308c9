# The Python module `bedmix` (docs/python.md): the component libraries bound with pybind11. Built
# into build/<preset>/python/ so that PYTHONPATH=build/<preset>/python makes `import bedmix` work
# from the build tree. Only added when cmake/BedmixPython.cmake found pybind11, Python and numpy.
pybind11_add_module(bedmix_python MODULE module.cpp convert.cpp frames.cpp analysis.cpp run.cpp)
set_target_properties(bedmix_python PROPERTIES OUTPUT_NAME bedmix LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(bedmix_python PRIVATE bedmix::core bedmix::config bedmix::io bedmix::mixing bedmix::sim)
target_compile_definitions(bedmix_python PRIVATE BEDMIX_VERSION="${PROJECT_VERSION}")
