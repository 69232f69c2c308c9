bedmix_globbed_component(mixing DEPENDS bedmix::core nanoflann::nanoflann Eigen3::Eigen OpenMP::OpenMP_CXX Threads::Threads)
# GCC 12 reports a false "may be used uninitialized" inside its own avx512fintrin.h when Eigen is
# inlined with -march=native (GCC bug 105593, fixed in GCC 13).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13 AND TARGET bedmix_mixing)
  get_target_property(mixing_type bedmix_mixing TYPE)
  if(NOT mixing_type STREQUAL "INTERFACE_LIBRARY")
    target_compile_options(bedmix_mixing PRIVATE -Wno-maybe-uninitialized)
  endif()
endif()
# The neighbour searches rank by squared distances that must be bit-identical however the compiler
# inlines or vectorises them (see neighbours.cpp): no fused multiply-adds there.
set_source_files_properties(neighbours.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
