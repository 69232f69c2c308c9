bedmix_globbed_component(dem DEPENDS bedmix::core fmt::fmt OpenMP::OpenMP_CXX)
# sqrt without the errno branch: the kernels never take roots of negative numbers, and NaNs are
# caught by the solver's finiteness checks.
target_compile_options(bedmix_dem PRIVATE -fno-math-errno)
# lanes.hpp passes GCC vector types by value between always-inlined functions; without AVX
# (the portable presets) GCC would warn that the ABI of such calls differs, though none is made.
target_compile_options(bedmix_dem PRIVATE -Wno-psabi)
# The pair loop of the force pass is vectorized; on the AVX-512 machine of bench/results/dem.md
# (AMD EPYC, Zen 5) 256-bit vectors ran the settled bed 17 % faster than 512-bit ones (best of
# three: 9.52e6 against 8.12e6 particle-steps per second), and the DPM bed's DEM 4 % faster.
# An x86 option: only where the compiler takes it.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-mprefer-vector-width=256 BEDMIX_HAS_PREFER_VECTOR_WIDTH)
if(BEDMIX_HAS_PREFER_VECTOR_WIDTH)
  target_compile_options(bedmix_dem PRIVATE -mprefer-vector-width=256)
endif()
