find_package(GTest REQUIRED)
include(GoogleTest)

set(LANDSCAPE_TEST_DEFINITIONS
  LANDSCAPE_SHARED_DATA="${LANDSCAPE_SHARED_DATA}"
  LANDSCAPE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  LANDSCAPE_CLI="$<TARGET_FILE:landscape>")

# The helpers every test uses, compiled once.
add_library(landscape_test_support STATIC test_support.cpp)
target_link_libraries(landscape_test_support PUBLIC GTest::gtest PRIVATE landscape_warnings)
target_compile_definitions(landscape_test_support PRIVATE ${LANDSCAPE_TEST_DEFINITIONS})
target_compile_features(landscape_test_support PUBLIC cxx_std_17)

# One gtest executable per file.
function(landscape_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE landscape_slam landscape_test_support GTest::gtest GTest::gtest_main
                                        landscape_warnings)
  target_compile_definitions(${name} PRIVATE ${LANDSCAPE_TEST_DEFINITIONS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  add_dependencies(${name} landscape)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

landscape_test(test_log_readers)
landscape_test(test_scan_cloud)
landscape_test(test_cloud_io)
landscape_test(test_cli)
landscape_test(test_simulation)
landscape_test(test_simulation3d)
landscape_test(test_classifier3d)
landscape_test(test_evaluation)
landscape_test(test_landscape_filter)
landscape_test(test_classifier)
landscape_test(test_slam)
target_link_libraries(test_slam PRIVATE ZLIB::ZLIB)  # writes a gzip log
landscape_test(test_occupancy_map)
landscape_test(test_real_3d)  # the real KITTI 00 frames of ../shared/data/semantickitti-00
landscape_test(test_filter_custom_point)
landscape_test(test_windowed_stream)
landscape_test(test_rosbag)  # writes small bags with rosbag_storage
target_include_directories(test_rosbag SYSTEM PRIVATE ${LANDSCAPE_ROSBAG_INCLUDE_DIRS})
target_link_libraries(test_rosbag PRIVATE ${LANDSCAPE_ROSBAG_LIBRARIES})

# Every C++ source formatted as .clang-format says (a diff fails).
find_program(CLANG_FORMAT clang-format REQUIRED)
add_test(NAME clang_format COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DCLANG_FORMAT=${CLANG_FORMAT}
  -P ${CMAKE_CURRENT_SOURCE_DIR}/format_check.cmake)

# The installed package, used from a separate project through find_package().
add_test(NAME downstream_find_package
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
    -DBUILD_DIR=${CMAKE_BINARY_DIR}
    -DWORK_DIR=${CMAKE_BINARY_DIR}/downstream-test
    -DLOG=${LANDSCAPE_SHARED_DATA}/cmu16833/robotdata1.log
    -P ${CMAKE_CURRENT_SOURCE_DIR}/downstream/run.cmake)
set_tests_properties(downstream_find_package PROPERTIES TIMEOUT 900)

# The Python package's tests (pytest on build/python), on the real data too.
if(LANDSCAPE_BUILD_PYTHON)
  add_test(NAME python_package COMMAND ${PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_package PROPERTIES TIMEOUT 900 ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;LANDSCAPE_CLI=$<TARGET_FILE:landscape>;LANDSCAPE_SHARED_DATA=${LANDSCAPE_SHARED_DATA};LANDSCAPE_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
  add_test(NAME python_pip_install COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/python/pip_install.sh
    ${PYTHON_EXECUTABLE} ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties(python_pip_install PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
endif()

if(LANDSCAPE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
