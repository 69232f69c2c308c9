add_executable(bench_fluid bench_gas_step.cpp)
target_link_libraries(bench_fluid PRIVATE bedmix::fluid bedmix::closures bedmix::core benchmark::benchmark_main)
set_target_properties(bench_fluid PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# GCC 12 reports false -Wmaybe-uninitialized inside Eigen's AVX-512 kernels with -march=native.
target_compile_options(bench_fluid PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
