find_package(benchmark REQUIRED)

# The shared datasets sit next to the project (../shared/data); the benchmark
# falls back to a phantom of the same size when they are absent.
add_executable(bench_reference reference_bench.cpp)
target_link_libraries(bench_reference PRIVATE lamina_reference benchmark::benchmark)
target_compile_definitions(bench_reference PRIVATE LAMINA_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
