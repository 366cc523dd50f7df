find_package(benchmark REQUIRED)

# The benchmarks read the repository's volumes (data/).
add_executable(bench_reference reference_bench.cpp)
target_link_libraries(bench_reference PRIVATE lamina_reference benchmark::benchmark)
target_compile_definitions(bench_reference PRIVATE LAMINA_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

if(TARGET lamina_render)
  add_executable(bench_slice3d slice3d_bench.cpp)
  target_link_libraries(bench_slice3d PRIVATE lamina_render benchmark::benchmark)
  target_compile_definitions(bench_slice3d PRIVATE LAMINA_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
endif()

if(TARGET lamina_render)
  add_executable(bench_skipping skipping_bench.cpp)
  target_link_libraries(bench_skipping PRIVATE lamina_render benchmark::benchmark)
  # The scenes' transfer functions, shared with the tests (tests/support).
  target_include_directories(bench_skipping PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(bench_skipping PRIVATE LAMINA_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
endif()
