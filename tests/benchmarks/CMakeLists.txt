find_package(benchmark REQUIRED)

function(landscape_benchmark name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE landscape_slam benchmark::benchmark landscape_warnings)
  target_compile_definitions(${name} PRIVATE LANDSCAPE_SHARED_DATA="${LANDSCAPE_SHARED_DATA}")
endfunction()

landscape_benchmark(bench_readers)
landscape_benchmark(bench_simulation)
landscape_benchmark(bench_kdtree)
landscape_benchmark(bench_classifier)
target_link_libraries(bench_classifier PRIVATE Ceres::ceres)
landscape_benchmark(bench_octomap)
