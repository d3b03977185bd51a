#pragma once
/// \file rosbag_reader.h  ROS 1 bags as laser logs (rosbag format 2.0, read with rosbag_storage).
///
/// A bag's sensor_msgs/LaserScan messages become Scans: the geometry (angle_min, angle_increment,
/// range_min, range_max) from each message, readings outside [range_min, range_max) no returns, the
/// stamp from the header (the bag's receive time where the header has none). The odometry is the
/// nav_msgs/Odometry topic, or else /tf from the odometry frame to the robot base: each scan takes
/// the last pose at or before its stamp (what CARMEN's loggers recorded); the laser's mount on the base is
/// the /tf_static chain from the scan's frame. Scans come in the bag's time order. ROS 2 bags (rosbag2:
/// SQLite or MCAP) are not read: Debian 12 ships no rosbag2 library.

#include <memory>
#include <string>

#include "landscape/io/log_reader.h"

namespace landscape {

/// Opens a ROS 1 bag as a laser log. \throws InputError naming the file and the problem.
std::unique_ptr<LogReader> openRosBag(const std::string& path, const BagTopics& topics = {});

}  // namespace landscape
