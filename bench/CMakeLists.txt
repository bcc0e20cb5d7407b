# Google Benchmark micro-benchmarks of engine kernels (bench/engine_bench.cpp says what each
# times). Whole-process figures are `grainlab bench` (docs/performance.md).
add_executable(engine_bench engine_bench.cpp)
target_include_directories(engine_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(engine_bench PRIVATE grainlab_flags grainlab::dem benchmark::benchmark)
