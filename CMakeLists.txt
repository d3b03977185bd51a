cmake_minimum_required(VERSION 3.16)
# C is enabled on purpose: PCL's config pulls in VTK, whose config needs MPI::MPI_C.
project(landscape_slam VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(LANDSCAPE_BUILD_TESTS "Build the tests" ON)
option(LANDSCAPE_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(LANDSCAPE_FUZZ "Build only the libFuzzer targets of the readers (needs clang)" OFF)
option(LANDSCAPE_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
if(LANDSCAPE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
set(LANDSCAPE_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder of the real data sets used by tests and benchmarks")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(PCL 1.10 REQUIRED COMPONENTS common kdtree search filters registration io sample_consensus segmentation)
find_package(octomap REQUIRED)
find_package(Ceres REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(yaml-cpp REQUIRED)
include(cmake/rosbag.cmake)

# Per-target warnings, used by every target of the project.
add_library(landscape_warnings INTERFACE)
target_compile_options(landscape_warnings INTERFACE -Wall -Wextra -Wpedantic)

# ---- fuzzing build: only the readers' libFuzzer targets ---------------------
if(LANDSCAPE_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()

# ---- core library -----------------------------------------------------------
# The bag reader alone sees the ROS headers (cmake/rosbag.cmake).
add_library(landscape_rosbag_reader OBJECT src/rosbag_reader.cpp)
target_compile_features(landscape_rosbag_reader PRIVATE cxx_std_17)
target_include_directories(landscape_rosbag_reader PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(landscape_rosbag_reader SYSTEM PRIVATE ${LANDSCAPE_ROSBAG_INCLUDE_DIRS})
target_link_libraries(landscape_rosbag_reader PRIVATE Eigen3::Eigen landscape_warnings)
set_target_properties(landscape_rosbag_reader PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(landscape_slam
  src/error.cpp
  src/line_source.cpp
  src/format.cpp
  src/log_readers.cpp
  src/cloud_io.cpp
  src/frame_reader.cpp
  src/atomic_output.cpp
  src/occupancy_grid.cpp
  src/labels.cpp
  src/trajectory.cpp
  src/image.cpp
  src/simulation.cpp
  src/simulation3d.cpp
  src/evaluation.cpp
  src/point_index.cpp
  src/landscape_classifier.cpp
  src/scan_classifier.cpp
  src/cmu_writer.cpp
  src/registration.cpp
  src/log_noise.cpp
  src/correlative_matcher.cpp
  src/occupancy_map.cpp
  src/voxel_nodes.cpp
  src/ground.cpp
  src/sequence_classifier.cpp
  src/lidar.cpp
  src/pose_graph.cpp
  src/slam2d.cpp
  src/slam3d.cpp
  filters/src/landscape_filter.cpp
  $<TARGET_OBJECTS:landscape_rosbag_reader>
)
add_library(landscape_slam::landscape_slam ALIAS landscape_slam)
target_compile_features(landscape_slam PUBLIC cxx_std_17)
target_include_directories(landscape_slam PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/filters/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# PCL's and OctoMap's variables carry absolute paths (VTK, Qt, OpenNI through pcl_io): they are
# used for the build only. Installed, the target names the PCL and OctoMap libraries it links and
# landscape_slamConfig.cmake finds the PCL components the public headers need (common, kdtree,
# search, filters: no VTK, so a downstream project(app CXX) works) and adds their include dirs.
set(LANDSCAPE_INSTALLED_LIBRARIES pcl_common pcl_kdtree pcl_octree pcl_search pcl_filters pcl_features
  pcl_registration pcl_sample_consensus pcl_segmentation pcl_io octomap octomath)
target_include_directories(landscape_slam SYSTEM PUBLIC "$<BUILD_INTERFACE:${PCL_INCLUDE_DIRS};${OCTOMAP_INCLUDE_DIRS}>")
target_link_libraries(landscape_slam
  PUBLIC "$<BUILD_INTERFACE:${PCL_LIBRARIES};${OCTOMAP_LIBRARIES}>"
         "$<INSTALL_INTERFACE:${LANDSCAPE_INSTALLED_LIBRARIES}>" Eigen3::Eigen
  PRIVATE ZLIB::ZLIB PNG::PNG Ceres::ceres yaml-cpp ${LANDSCAPE_ROSBAG_LIBRARIES} $<BUILD_INTERFACE:landscape_warnings>)
set(LANDSCAPE_PCL_DEFINITIONS "")
foreach(definition ${PCL_DEFINITIONS})
  string(REGEX REPLACE "^-D" "" definition "${definition}")
  list(APPEND LANDSCAPE_PCL_DEFINITIONS "${definition}")
endforeach()
if(LANDSCAPE_PCL_DEFINITIONS)
  target_compile_definitions(landscape_slam PUBLIC "$<BUILD_INTERFACE:${LANDSCAPE_PCL_DEFINITIONS}>")
endif()
set_target_properties(landscape_slam PROPERTIES POSITION_INDEPENDENT_CODE ON)

# ---- command-line tool ------------------------------------------------------
add_executable(landscape
  tools/landscape.cpp
  tools/cmd_info.cpp
  tools/cmd_convert.cpp
  tools/cmd_simulate.cpp
  tools/cmd_eval.cpp
  tools/cmd_classify.cpp
  tools/cmd_register.cpp
  tools/cmd_slam.cpp
  tools/cmd_map.cpp
  tools/map_outputs.cpp
)
target_link_libraries(landscape PRIVATE landscape_slam CLI11::CLI11
  nlohmann_json::nlohmann_json landscape_warnings)

# ---- install + export -------------------------------------------------------
install(TARGETS landscape_slam landscape EXPORT landscape_slamTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/landscape filters/include/landscape DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT landscape_slamTargets NAMESPACE landscape_slam::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/landscape_slam)
configure_package_config_file(cmake/landscape_slamConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/landscape_slamConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/landscape_slam)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/landscape_slamConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/landscape_slamConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/landscape_slamConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/landscape_slam)

if(LANDSCAPE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# The results tables of docs/results.md (scripts/results runs them).
add_executable(results_3d tools/results_3d.cpp)
target_link_libraries(results_3d PRIVATE landscape_slam landscape_warnings)
add_executable(results_classifier tools/results_classifier.cpp)
target_link_libraries(results_classifier PRIVATE landscape_slam landscape_warnings)
add_executable(results_registration tools/results_registration.cpp)
target_link_libraries(results_registration PRIVATE landscape_slam landscape_warnings)
target_compile_definitions(results_registration PRIVATE LANDSCAPE_SHARED_DATA="${LANDSCAPE_SHARED_DATA}")
