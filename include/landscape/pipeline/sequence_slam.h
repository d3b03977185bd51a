#pragma once
/// \file sequence_slam.h  SLAM over a 3D sequence (DynamicMap, KITTI or cloud folder; the frames'
/// poses are the odometry): each frame classified against the frames around it (the window
/// aligned by ICP), its static points registered onto the submap of the last keyframes
/// (Slam3D), and inserted at that pose into the OctoMap.

#include <string>

#include "landscape/core/trajectory.h"
#include "landscape/io/frame_reader.h"
#include "landscape/pipeline/log_slam.h"
#include "landscape/pipeline/map_products.h"
#include "landscape/slam/slam3d.h"

namespace landscape {

struct SequenceSlamParams {
  Format format = Format::Auto;
  BagTopics topics;  ///< a ROS 1 bag of PointCloud2: the cloud and odometry topics
  PointsFrame points_frame = PointsFrame::Auto;
  bool filter = true;
  bool odometry_only = false;
  double scan_rate = kDefaultScanRate;  ///< frames per second when the frames carry no stamps
  TrajectoryFormat trajectory_format = TrajectoryFormat::Tum;
  SequenceFilterParams sequence;
  Slam3DParams slam;
  MapOutputParams map;
  WarningHandler warnings;  ///< none: "landscape: warning: ..." on stderr
};

struct SequenceSlamResult {
  Trajectory3 trajectory;        ///< the sensor's, in the sequence's frame, one pose per frame
  bool stamps_invented = false;  ///< the frames had no stamps: scan_rate stamped them
  std::size_t frames = 0, points = 0, dynamic_points = 0, keyframes = 0, registrations_rejected = 0;
  double classify_ms = 0.0, register_ms = 0.0, insert_ms = 0.0, total_ms = 0.0;
  std::string summary_json;  ///< what summary.json holds
};

/// \brief `landscape slam SEQUENCE`: writes trajectory.tum (+ trajectory.txt), map.bt (+ map.ot),
/// static_points.pcd, removed_points.pcd, map.png and summary.json, all or nothing.
/// trajectory.tum and the map products are in the sequence's own frame, like gt_cloud.pcd.
class SequenceSlamPipeline {
 public:
  explicit SequenceSlamPipeline(SequenceSlamParams params) : params_(std::move(params)) {}
  SequenceSlamResult run(const std::string& input, const std::string& out_folder);

 private:
  SequenceSlamParams params_;
};

}  // namespace landscape
