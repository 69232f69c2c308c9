bedmix_globbed_tests(dem DEPENDS bedmix::dem bedmix::closures)
# test_lanes.cpp uses dem/lanes.hpp's vector types (see src/dem/CMakeLists.txt on -Wno-psabi).
target_compile_options(test_dem PRIVATE -Wno-psabi)
