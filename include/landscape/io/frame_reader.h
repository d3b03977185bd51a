#pragma once
/// \file frame_reader.h  Any input as a stream of clouds with their sensor poses.

#include <memory>
#include <string>
#include <vector>

#include "landscape/core/format.h"
#include "landscape/io/cloud_io.h"
#include "landscape/io/log_reader.h"

namespace landscape {

/// \brief One frame of any input: a cloud in the sensor frame whose `sensor_origin_` /
/// `sensor_orientation_` hold the sensor pose in the odometry (or world) frame.
struct Frame {
  std::size_t index = 0;
  double timestamp = 0.0;
  std::size_t beams = 0;  ///< beams of the scan (laser logs) or points of the cloud
  Cloud cloud;
};

/// \brief The frame the points of a sequence's clouds are written in.
enum class PointsFrame {
  Auto,    ///< the layout's own convention: world for DynamicMap, sensor for KITTI and cloud folders
  World,   ///< the points are in the world frame; the pose (VIEWPOINT) is only the rays' origin
  Sensor,  ///< the points are in the sensor frame; the pose moves them into the world (PCL's convention)
};
/// The name on the command line and in JSON ("auto", "world", "sensor").
std::string pointsFrameName(PointsFrame frame);
/// Every name pointsFrameName() returns, in enum order.
std::vector<std::string> pointsFrameNames();
/// Inverse of pointsFrameName(). \throws std::invalid_argument for an unknown name.
PointsFrame parsePointsFrame(const std::string& name);

/// Whether `path` is a 3D sequence: a sequence folder (isSequence), or a ROS 1 bag whose scans are
/// sensor_msgs/PointCloud2 (the --scan-topic asked for is one, or the bag has no LaserScan).
/// \throws InputError for an input that cannot be read.
bool isSequenceInput(const std::string& path, Format format, const BagTopics& topics = {});

class CloudBagReader;

/// \brief Streams frames from a laser log (one per scan), a single cloud (one frame), a ROS 1 bag
/// of sensor_msgs/PointCloud2 (one per message, sensor-frame points, the pose from its odometry
/// and /tf_static) or a sequence folder (one per file, loaded when reached): DynamicMap (the pose in each
/// PCD's VIEWPOINT; the points in the world frame, as the KTH DynamicMap benchmark writes them, unless
/// `points` says Sensor), KITTI (`velodyne/*.bin`, the poses from `poses.txt`, moved into the LiDAR's frame
/// by `calib.txt`'s Tr when there is one) or a cloud folder (`*.pcd` / `*.ply`, the poses from
/// `trajectory.tum`, whose stamps become the frames' timestamps).
class FrameReader {
 public:
  /// \throws InputError for a missing or unreadable input.
  /// `points`: the frame of a DynamicMap or cloud folder's points (KITTI's are always the LiDAR's).
  explicit FrameReader(const std::string& path, Format format = Format::Auto, const BagTopics& topics = {},
                       PointsFrame points = PointsFrame::Auto);
  ~FrameReader();

  /// Next frame; false at the end. \throws InputError on bad input.
  bool next(Frame& frame);
  Format format() const { return format_; }
  /// The frame the files' points are in (Auto resolved; Sensor for laser logs and single clouds).
  PointsFrame pointsFrame() const { return points_; }
  /// Whether the frames carry real time stamps (a cloud folder's trajectory.tum, a KITTI
  /// sequence's times.txt, a laser log with times); else Frame::timestamp is the frame index.
  bool hasStamps() const { return log_ ? log_->stats().has_timestamps : bag_ != nullptr || !stamps_.empty(); }
  /// The underlying laser log reader, or nullptr for clouds.
  const LogReader* log() const { return log_.get(); }
  /// Frames the input holds, when known before reading (clouds and folders), else 0 (logs, bags).
  std::size_t knownFrameCount() const { return files_.size(); }
  /// The last scan read (laser logs only).
  const Scan& lastScan() const { return scan_; }

 private:
  std::string path_;
  Format format_;
  PointsFrame points_ = PointsFrame::Sensor;
  std::unique_ptr<LogReader> log_;
  std::unique_ptr<CloudBagReader> bag_;  ///< a bag of PointCloud2
  Scan scan_;
  std::vector<std::string> files_;
  std::vector<Eigen::Isometry3d> poses_;  ///< KITTI and cloud folders: each file's sensor pose
  std::vector<double> stamps_;            ///< cloud folders and KITTI times.txt: the frames' stamps
  std::size_t next_file_ = 0;
};

}  // namespace landscape
