bedmix_globbed_tests(fluid DEPENDS bedmix::fluid)
# GCC 12 reports false -Wmaybe-uninitialized inside Eigen's AVX-512 kernels with -march=native
# (test_struct_multigrid.cpp's sparse products), as src/fluid does.
target_compile_options(test_fluid PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
