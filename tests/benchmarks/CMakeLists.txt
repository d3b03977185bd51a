find_package(benchmark REQUIRED)

function(landscape_benchmark name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE landscape_slam benchmark::benchmark landscape_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${name} PRIVATE LANDSCAPE_SHARED_DATA="${LANDSCAPE_SHARED_DATA}")
endfunction()

landscape_benchmark(bench_readers)
landscape_benchmark(bench_simulation)
landscape_benchmark(bench_kdtree)
landscape_benchmark(bench_classifier)
target_link_libraries(bench_classifier PRIVATE Ceres::ceres)
landscape_benchmark(bench_octomap)
# The filter called from C++, beside the same call from Python (scripts/bench-python).
add_executable(bench_filter_call bench_filter_call.cpp)
target_link_libraries(bench_filter_call PRIVATE landscape_slam landscape_warnings)
