# libFuzzer targets (configure with clang, -DLANDSCAPE_SANITIZE=ON -DLANDSCAPE_FUZZ=ON; `make fuzz`).
# The library's modules are built with the fuzzer's coverage instrumentation (the top
# CMakeLists.txt adds it); each target links the modules it reaches. `landscape_fuzz` builds them
# all and the seed writer, nothing else.
set(LANDSCAPE_FUZZ_READERS cmu carmen carmen-gz dpslam bag pcd ply csv kitti map
    labels tum relations wean kitti-label sequence detect)
function(landscape_fuzz_target name source)
  add_executable(fuzz_${name} ${source})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
endfunction()
# one binary for the readers, compiled and linked once; fuzz_<reader> links to it pick the reader
landscape_fuzz_target(reader fuzz_reader.cpp landscape_slam_io landscape_slam_map landscape_slam_eval)
foreach(target ${LANDSCAPE_FUZZ_READERS})
  add_custom_command(TARGET fuzz_reader POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E create_symlink fuzz_reader $<TARGET_FILE_DIR:fuzz_reader>/fuzz_${target})
endforeach()
landscape_fuzz_target(pipeline fuzz_pipeline.cpp landscape_slam_pipeline)
# the bag target's seeds: small whole bags, written by rosbag_storage itself (scripts/fuzz runs it)
add_executable(make_bag_seeds make_bag_seeds.cpp)
target_compile_features(make_bag_seeds PRIVATE cxx_std_17)
target_include_directories(make_bag_seeds SYSTEM PRIVATE ${LANDSCAPE_ROSBAG_INCLUDE_DIRS})
target_link_libraries(make_bag_seeds PRIVATE ${LANDSCAPE_ROSBAG_LIBRARIES})
add_custom_target(landscape_fuzz)
add_dependencies(landscape_fuzz fuzz_reader fuzz_pipeline make_bag_seeds)
