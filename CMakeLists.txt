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
option(LANDSCAPE_FUZZ "Add the libFuzzer targets of the readers and the pipeline, the library with
  their coverage instrumentation (needs clang and LANDSCAPE_SANITIZE)" OFF)
option(LANDSCAPE_BUILD_PYTHON "Build the Python package (pybind11)" ON)
option(LANDSCAPE_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
if(LANDSCAPE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # Under ASan, Eigen switches to its own aligned allocator (Memory.h: EIGEN_MALLOC_ALREADY_ALIGNED
  # is 0 when __SANITIZE_ADDRESS__ is defined), while Debian's PCL, built without ASan, allocates
  # with malloc: a VectorXf that PCL's RANSAC allocates and our code frees was then freed by the
  # wrong allocator (a heap-buffer-overflow report). ASan's malloc is 16-byte aligned on x86-64,
  # which is all Eigen asks of malloc here, so the instrumented build allocates as PCL does.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
set(LANDSCAPE_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder of the real data sets used by tests and benchmarks")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(PCL 1.10 REQUIRED COMPONENTS common kdtree search filters registration io sample_consensus)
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

# ---- fuzzing: the sanitizers' build with libFuzzer's coverage (`make fuzz` builds only the
# landscape_fuzz target: the fuzz targets and the modules they link) ---------------------------
if(LANDSCAPE_FUZZ)
  if(NOT LANDSCAPE_SANITIZE OR NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LANDSCAPE_FUZZ needs clang and LANDSCAPE_SANITIZE=ON (make fuzz does both)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# ---- the library, one target per module -----------------------------------
# src/<module>/ and include/landscape/<module>/; each module links the modules it uses, so a user
# of the filter (classifier) does not link the simulators. landscape_slam::landscape_slam is all
# of them. Private headers (plumbing) live in src/ and are not installed.
set(LANDSCAPE_MODULES core io registration classifier map slam sim eval viz pipeline)
function(landscape_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPENDS;LIBRARIES" ${ARGN})
  add_library(landscape_slam_${name} STATIC ${M_SOURCES})
  add_library(landscape_slam::${name} ALIAS landscape_slam_${name})
  set_target_properties(landscape_slam_${name} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  target_compile_features(landscape_slam_${name} PUBLIC cxx_std_17)
  target_include_directories(landscape_slam_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  set(deps "")
  foreach(d ${M_DEPENDS})
    list(APPEND deps landscape_slam_${d})
  endforeach()
  target_link_libraries(landscape_slam_${name} PUBLIC ${deps} PRIVATE ${M_LIBRARIES} $<BUILD_INTERFACE:landscape_warnings>)
endfunction()

# The bag reader alone sees the ROS headers (cmake/rosbag.cmake).
add_library(landscape_rosbag_reader OBJECT src/io/rosbag_reader.cpp)
target_compile_features(landscape_rosbag_reader PRIVATE cxx_std_17)
target_include_directories(landscape_rosbag_reader PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(landscape_rosbag_reader SYSTEM PRIVATE ${LANDSCAPE_ROSBAG_INCLUDE_DIRS})
# core's usage requirements: the include folders, PCL's and Eigen's (the PointCloud2 reader fills clouds)
target_link_libraries(landscape_rosbag_reader PRIVATE landscape_slam_core landscape_warnings)
set_target_properties(landscape_rosbag_reader PROPERTIES POSITION_INDEPENDENT_CODE ON)

landscape_module(core
  SOURCES src/core/error.cpp src/core/line_source.cpp src/core/format.cpp src/core/atomic_output.cpp
          src/core/labels.cpp src/core/trajectory.cpp src/core/point_index.cpp src/core/voxel_nodes.cpp
          src/core/progress.cpp src/core/spool.cpp
  LIBRARIES ZLIB::ZLIB)
landscape_module(io
  SOURCES src/io/log_readers.cpp src/io/cloud_io.cpp src/io/frame_reader.cpp src/io/cmu_writer.cpp
          src/io/lidar.cpp $<TARGET_OBJECTS:landscape_rosbag_reader>
  DEPENDS core
  LIBRARIES ${LANDSCAPE_ROSBAG_LIBRARIES})
landscape_module(registration
  SOURCES src/registration/registration.cpp src/registration/correlative_matcher.cpp
  DEPENDS core)
landscape_module(classifier
  SOURCES src/classifier/landscape_classifier.cpp src/classifier/scan_classifier.cpp
          src/classifier/sequence_classifier.cpp src/classifier/ground.cpp filters/src/landscape_filter.cpp
  DEPENDS core io registration)
landscape_module(map
  SOURCES src/map/occupancy_map.cpp src/map/occupancy_grid.cpp
  DEPENDS core io
  LIBRARIES PNG::PNG yaml-cpp)
landscape_module(slam
  SOURCES src/slam/pose_graph.cpp src/slam/slam2d.cpp src/slam/slam3d.cpp
  DEPENDS core registration classifier
  LIBRARIES Ceres::ceres)
landscape_module(sim
  SOURCES src/sim/simulation.cpp src/sim/simulation3d.cpp src/sim/log_noise.cpp
  DEPENDS core io map)
landscape_module(eval
  SOURCES src/eval/evaluation.cpp
  DEPENDS core io map)
landscape_module(viz
  SOURCES src/viz/image.cpp
  DEPENDS core map
  LIBRARIES PNG::PNG)
landscape_module(pipeline
  SOURCES src/pipeline/map_products.cpp src/pipeline/log_slam.cpp src/pipeline/sequence_slam.cpp
          src/pipeline/sequence_map.cpp src/pipeline/log_map.cpp src/pipeline/log_classify.cpp
          src/pipeline/register_files.cpp
  DEPENDS core io registration classifier map slam viz
  LIBRARIES nlohmann_json::nlohmann_json)

# core carries the include folders and the third-party libraries every module's headers use.
target_include_directories(landscape_slam_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/filters/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# PCL's and OctoMap's variables carry absolute paths (VTK, Qt, OpenNI through pcl_io): they are
# used for the build only. Installed, the targets name the PCL and OctoMap libraries they link and
# landscape_slamConfig.cmake finds the PCL components the public headers need (common, kdtree,
# search, filters: no VTK, so a downstream project(app CXX) works) and adds their include dirs.
set(LANDSCAPE_INSTALLED_LIBRARIES pcl_common pcl_kdtree pcl_octree pcl_search pcl_filters pcl_features
  pcl_registration pcl_sample_consensus pcl_io octomap octomath)
target_include_directories(landscape_slam_core SYSTEM PUBLIC "$<BUILD_INTERFACE:${PCL_INCLUDE_DIRS};${OCTOMAP_INCLUDE_DIRS}>")
target_link_libraries(landscape_slam_core
  PUBLIC "$<BUILD_INTERFACE:${PCL_LIBRARIES};${OCTOMAP_LIBRARIES}>"
         "$<INSTALL_INTERFACE:${LANDSCAPE_INSTALLED_LIBRARIES}>" Eigen3::Eigen)
set(LANDSCAPE_PCL_DEFINITIONS "")
foreach(definition ${PCL_DEFINITIONS})
  string(REGEX REPLACE "^-D" "" definition "${definition}")
  list(APPEND LANDSCAPE_PCL_DEFINITIONS "${definition}")
endforeach()
if(LANDSCAPE_PCL_DEFINITIONS)
  target_compile_definitions(landscape_slam_core PUBLIC "$<BUILD_INTERFACE:${LANDSCAPE_PCL_DEFINITIONS}>")
endif()

add_library(landscape_slam INTERFACE)
add_library(landscape_slam::landscape_slam ALIAS landscape_slam)
foreach(m ${LANDSCAPE_MODULES})
  target_link_libraries(landscape_slam INTERFACE landscape_slam_${m})
endforeach()

if(LANDSCAPE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# ---- command-line tool ------------------------------------------------------
add_executable(landscape
  tools/landscape.cpp
  tools/cli_common.cpp
  tools/cmd_info.cpp
  tools/cmd_convert.cpp
  tools/cmd_simulate.cpp
  tools/cmd_eval.cpp
  tools/cmd_classify.cpp
  tools/cmd_register.cpp
  tools/cmd_slam.cpp
  tools/cmd_map.cpp
  tools/map_options.cpp
)
target_link_libraries(landscape PRIVATE landscape_slam CLI11::CLI11
  nlohmann_json::nlohmann_json landscape_warnings)
target_include_directories(landscape PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Each subcommand's file includes CLI11 (header only) and the pipelines' headers: compiled as two
# unity files the CLI takes about 0.6x the CPU time of eleven separate ones.
set_target_properties(landscape PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)

# ---- install + export -------------------------------------------------------
set(LANDSCAPE_MODULE_TARGETS "")
foreach(m ${LANDSCAPE_MODULES})
  list(APPEND LANDSCAPE_MODULE_TARGETS landscape_slam_${m})
endforeach()
install(TARGETS landscape_slam ${LANDSCAPE_MODULE_TARGETS} landscape EXPORT landscape_slamTargets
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

# ---- Python package ---------------------------------------------------------
# Debian's interpreter (python3-numpy and python3-pytest are installed for it), not one found
# first on PATH (pyenv, a virtualenv without numpy), unless PYTHON_EXECUTABLE is given.
if(LANDSCAPE_BUILD_PYTHON)
  if(NOT PYTHON_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python for the landscape package")
  endif()
  add_subdirectory(python)
endif()

if(LANDSCAPE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# The results tables of docs/results.md (scripts/results runs them), built with the benchmarks.
if(LANDSCAPE_BUILD_BENCHMARKS)
  add_executable(results_3d tools/results_3d.cpp)
  target_link_libraries(results_3d PRIVATE landscape_slam landscape_warnings)
  add_executable(results_classifier tools/results_classifier.cpp)
  target_link_libraries(results_classifier PRIVATE landscape_slam landscape_warnings)
  add_executable(results_registration tools/results_registration.cpp)
  target_link_libraries(results_registration PRIVATE landscape_slam landscape_warnings)
  target_compile_definitions(results_registration PRIVATE LANDSCAPE_SHARED_DATA="${LANDSCAPE_SHARED_DATA}")
  foreach(t results_3d results_classifier results_registration)
    target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    target_link_libraries(${t} PRIVATE CLI11::CLI11)
  endforeach()
endif()
