#pragma once
/// \file rosbag_reader.h  ROS 1 bags as laser logs or 3D sequences (rosbag format 2.0, read with
/// rosbag_storage).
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

#include "landscape/io/cloud_io.h"
#include "landscape/io/log_reader.h"

namespace landscape {

/// Opens a ROS 1 bag as a laser log. \throws InputError naming the file and the problem.
std::unique_ptr<LogReader> openRosBag(const std::string& path, const BagTopics& topics = {});

/// Whether a ROS 1 bag's scans are 3D clouds: the topic asked for (`topics.scan_topic`) is a
/// sensor_msgs/PointCloud2, or none is asked and the bag has PointCloud2 but no LaserScan topic.
/// \throws InputError for a bag that cannot be read.
bool bagHoldsClouds(const std::string& path, const BagTopics& topics);

class CloudBag;

/// \brief A ROS 1 bag's sensor_msgs/PointCloud2 messages (FLOAT32 x, y, z and optionally
/// intensity; NaN and origin points, no returns, dropped) as clouds in the sensor frame whose
/// sensor_origin_ / sensor_orientation_ hold the sensor pose: the odometry (nav_msgs/Odometry, or
/// /tf to the base) last at or before the cloud's stamp, composed with the /tf_static chain from
/// the cloud's frame to the base, in 3D.
class CloudBagReader {
 public:
  /// \throws InputError naming the file and the problem.
  CloudBagReader(const std::string& path, const BagTopics& topics);
  ~CloudBagReader();
  /// The next cloud and its stamp (s); false at the end. \throws InputError on a bad message.
  bool next(Cloud& cloud, double& stamp);

 private:
  std::unique_ptr<CloudBag> bag_;
};

}  // namespace landscape
