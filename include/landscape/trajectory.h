#pragma once
/// \file trajectory.h  Trajectories in the TUM format: `t x y z qx qy qz qw` per line.

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "landscape/pose.h"

namespace landscape {

/// \brief A planar pose with its time stamp (seconds).
struct StampedPose {
  double t = 0.0;
  Pose2D pose;
};
using Trajectory = std::vector<StampedPose>;

/// \brief Writes TUM lines (z = 0, rotation about z) atomically. \throws OutputError.
void writeTum(const std::string& path, const Trajectory& trajectory);

/// \brief Reads a TUM file; `#` starts a comment. Roll and pitch are dropped (planar yaw kept).
/// \throws InputError naming the file and line.
Trajectory readTum(const std::string& path);

/// \brief A 6-DoF pose with its time stamp (seconds): a 3D LiDAR's trajectory.
struct StampedPose3 {
  double t = 0.0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};
using Trajectory3 = std::vector<StampedPose3>;

/// \brief Writes TUM lines (full position and rotation) atomically. \throws OutputError.
void writeTum(const std::string& path, const Trajectory3& trajectory);

/// \brief Reads a TUM file with full 6-DoF poses; `#` starts a comment.
/// \throws InputError naming the file and line.
Trajectory3 readTum3(const std::string& path);

/// ATE of 3D positions: the RMSE after the least-squares rigid alignment of `predicted` onto
/// `truth` (Umeyama, no scale), pose i against pose i. \throws std::invalid_argument when the
/// sizes differ or there are none.
double ate3d(const std::vector<Eigen::Vector3d>& predicted, const std::vector<Eigen::Vector3d>& truth);

/// Re-expresses every pose relative to the first, so the first is at the origin with yaw 0.
Trajectory relativeToFirst(const Trajectory& trajectory);

}  // namespace landscape
