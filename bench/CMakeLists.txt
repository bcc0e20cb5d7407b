# Google Benchmark micro-benchmarks of engine kernels (added with the engine).
