find_package(benchmark REQUIRED)

# The shared datasets sit next to the project (../shared/data); the benchmark
# falls back to a phantom of the same size when they are absent.
add_executable(bench_reference reference_bench.cpp)
target_link_libraries(bench_reference PRIVATE lamina_reference benchmark::benchmark)
target_compile_definitions(bench_reference PRIVATE LAMINA_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")

if(TARGET lamina_render)
  add_executable(bench_slice3d slice3d_bench.cpp)
  target_link_libraries(bench_slice3d PRIVATE lamina_render benchmark::benchmark)
  target_compile_definitions(bench_slice3d PRIVATE LAMINA_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
endif()

if(TARGET lamina_render)
  add_executable(bench_skipping skipping_bench.cpp)
  target_link_libraries(bench_skipping PRIVATE lamina_render benchmark::benchmark)
  target_compile_definitions(bench_skipping PRIVATE LAMINA_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
endif()
