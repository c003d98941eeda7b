file(GLOB GRANSHEAR_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
list(FILTER GRANSHEAR_BENCH_SOURCES EXCLUDE REGEX "micro_bench\\.cpp$")
foreach(src ${GRANSHEAR_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE granshear_engine granshear_observables)
endforeach()

# Micro-benchmarks of single kernels on Google Benchmark (libbenchmark-dev).
find_package(benchmark REQUIRED)
add_executable(micro_bench micro_bench.cpp)
target_link_libraries(micro_bench PRIVATE granshear_engine benchmark::benchmark)
