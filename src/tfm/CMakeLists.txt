bedmix_globbed_component(tfm DEPENDS bedmix::core bedmix::closures bedmix::fluid bedmix::mixing Eigen3::Eigen OpenMP::OpenMP_CXX fmt::fmt)
# GCC 12 reports false -Wmaybe-uninitialized inside Eigen's AVX-512 kernels with -march=native.
target_compile_options(bedmix_tfm PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
