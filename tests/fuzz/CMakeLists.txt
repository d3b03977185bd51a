# libFuzzer targets for the readers (configure with clang and -DLANDSCAPE_FUZZ=ON; `make fuzz`).
# They link a readers-only library built with the fuzzer's coverage instrumentation.
set(LANDSCAPE_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
add_library(landscape_readers_fuzz STATIC
  ${PROJECT_SOURCE_DIR}/src/core/error.cpp
  ${PROJECT_SOURCE_DIR}/src/core/line_source.cpp
  ${PROJECT_SOURCE_DIR}/src/core/format.cpp
  ${PROJECT_SOURCE_DIR}/src/io/log_readers.cpp
  ${PROJECT_SOURCE_DIR}/src/io/rosbag_reader.cpp
  ${PROJECT_SOURCE_DIR}/src/io/cloud_io.cpp
  ${PROJECT_SOURCE_DIR}/src/core/atomic_output.cpp
  ${PROJECT_SOURCE_DIR}/src/map/occupancy_grid.cpp)
target_compile_features(landscape_readers_fuzz PUBLIC cxx_std_17)
target_include_directories(landscape_readers_fuzz PUBLIC ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/filters/include ${PROJECT_SOURCE_DIR}/src)
target_include_directories(landscape_readers_fuzz SYSTEM PUBLIC ${PCL_INCLUDE_DIRS})
target_include_directories(landscape_readers_fuzz SYSTEM PRIVATE ${LANDSCAPE_ROSBAG_INCLUDE_DIRS})
target_compile_definitions(landscape_readers_fuzz PUBLIC ${PCL_DEFINITIONS})
target_compile_options(landscape_readers_fuzz PRIVATE ${LANDSCAPE_FUZZ_FLAGS})
target_link_libraries(landscape_readers_fuzz PUBLIC ${PCL_LIBRARIES} Eigen3::Eigen ZLIB::ZLIB PNG::PNG yaml-cpp ${LANDSCAPE_ROSBAG_LIBRARIES})
foreach(target cmu carmen carmen-gz dpslam bag pcd ply csv kitti map)
  add_executable(fuzz_${target} fuzz_reader.cpp)
  target_compile_definitions(fuzz_${target} PRIVATE LANDSCAPE_FUZZ_TARGET="${target}")
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${target} PRIVATE landscape_readers_fuzz)
endforeach()
