bedmix_globbed_component(dem DEPENDS bedmix::core fmt::fmt OpenMP::OpenMP_CXX)
# sqrt without the errno branch: the kernels never take roots of negative numbers, and NaNs are
# caught by the solver's finiteness checks.
target_compile_options(bedmix_dem PRIVATE -fno-math-errno)
# lanes.hpp passes GCC vector types by value between always-inlined functions; without AVX
# (the portable presets) GCC would warn that the ABI of such calls differs, though none is made.
target_compile_options(bedmix_dem PRIVATE -Wno-psabi)
# The compiler's own vectorization in this component prefers 256-bit vectors. (The contact law
# of the force pass is written in explicit lanes, dem/lanes.hpp, 512-bit with AVX-512, and is not
# affected.) On the AVX-512 machine of bench/results/dem.md (AMD EPYC, Zen 5), when the law was
# still left to the compiler, 256-bit vectors ran the settled bed 17 % faster than 512-bit ones
# (9.52e6 against 8.12e6 particle-steps per second) and the DPM bed's DEM 4 % faster; with the
# explicit lanes, 512 for the remaining loops gave the same on one core and 2.69-2.91e7 against
# 3.10-3.13e7 on two threads (2026-12-22). An x86 option: only where the compiler takes it.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-mprefer-vector-width=256 BEDMIX_HAS_PREFER_VECTOR_WIDTH)
if(BEDMIX_HAS_PREFER_VECTOR_WIDTH)
  target_compile_options(bedmix_dem PRIVATE -mprefer-vector-width=256)
endif()
