# libFuzzer targets (configure with clang and -DLANDSCAPE_FUZZ=ON; `make fuzz`). The library's
# modules are built with the fuzzer's coverage instrumentation (the top CMakeLists.txt adds it in
# a fuzzing build); each target links the modules it reaches.
set(LANDSCAPE_FUZZ_READERS cmu carmen carmen-gz dpslam bag pcd ply csv kitti map
    labels tum relations wean kitti-label sequence detect)
function(landscape_fuzz_target name source)
  add_executable(fuzz_${name} ${source})
  target_compile_definitions(fuzz_${name} PRIVATE LANDSCAPE_FUZZ_TARGET="${name}")
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
endfunction()
foreach(target ${LANDSCAPE_FUZZ_READERS})
  landscape_fuzz_target(${target} fuzz_reader.cpp landscape_slam_io landscape_slam_map landscape_slam_eval)
endforeach()
landscape_fuzz_target(pipeline fuzz_pipeline.cpp landscape_slam_pipeline)
# the bag target's seeds: small whole bags, written by rosbag_storage itself (scripts/fuzz runs it)
add_executable(make_bag_seeds make_bag_seeds.cpp)
target_compile_features(make_bag_seeds PRIVATE cxx_std_17)
target_include_directories(make_bag_seeds SYSTEM PRIVATE ${LANDSCAPE_ROSBAG_INCLUDE_DIRS})
target_link_options(make_bag_seeds PRIVATE -fsanitize=address,undefined)  # built like the library
target_link_libraries(make_bag_seeds PRIVATE ${LANDSCAPE_ROSBAG_LIBRARIES})
