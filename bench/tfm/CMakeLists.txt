add_executable(bench_tfm bench_banded.cpp bench_tracers.cpp bench_two_fluid.cpp)
target_link_libraries(bench_tfm PRIVATE bedmix::tfm bedmix::sim benchmark::benchmark_main)
target_compile_definitions(bench_tfm PRIVATE BEDMIX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
