bedmix_globbed_component(fluid DEPENDS bedmix::core bedmix::closures Eigen3::Eigen OpenMP::OpenMP_CXX fmt::fmt)
# GCC 12 reports false -Wmaybe-uninitialized inside Eigen's AVX-512 kernels with -march=native.
target_compile_options(bedmix_fluid PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
# hypre's Struct multigrid for the pressure correction (cmake/BedmixHypre.cmake), when found:
# linear/struct_multigrid.cpp compiles its hypre calls only with BEDMIX_HAVE_HYPRE.
if(BEDMIX_HYPRE_BUILD)
  target_link_libraries(bedmix_fluid PRIVATE bedmix::hypre)
  target_compile_definitions(bedmix_fluid PRIVATE BEDMIX_HAVE_HYPRE=1)
endif()
