# ROS 1 bag reading with Debian 12's rosbag_storage. Its CMake config cannot be used (pluginlib's
# pulls in ament, which needs a Python module Debian does not ship), so the headers and libraries
# are found directly. Only src/rosbag_reader.cpp sees these headers; the libraries are linked by
# name, so no absolute path reaches the exported targets.
find_path(LANDSCAPE_ROSBAG_INCLUDE_DIR rosbag/bag.h REQUIRED)
find_path(LANDSCAPE_LASERSCAN_INCLUDE_DIR sensor_msgs/LaserScan.h REQUIRED)
set(LANDSCAPE_ROSBAG_INCLUDE_DIRS ${LANDSCAPE_ROSBAG_INCLUDE_DIR} ${LANDSCAPE_LASERSCAN_INCLUDE_DIR})
# rosbag/bag.h includes pluginlib (encryption plugins), which includes the ROS 2 class_loader
foreach(dir pluginlib class_loader rcpputils rcutils ament_index_cpp)
  find_path(LANDSCAPE_${dir}_DIR NAMES ${dir} PATHS /usr/include/${dir} NO_DEFAULT_PATH REQUIRED)
  list(APPEND LANDSCAPE_ROSBAG_INCLUDE_DIRS ${LANDSCAPE_${dir}_DIR})
endforeach()
# bz2 and roslz4 (rosbag_storage's own compressors): the bag check decompresses chunks to walk them
foreach(lib rosbag_storage roscpp_serialization rostime cpp_common console_bridge bz2 roslz4)
  find_library(LANDSCAPE_${lib}_LIBRARY ${lib} REQUIRED)
endforeach()
set(LANDSCAPE_ROSBAG_LIBRARIES rosbag_storage roscpp_serialization rostime cpp_common console_bridge bz2 roslz4)
