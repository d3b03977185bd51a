#pragma once
/// \file trajectory.h  Trajectories in the TUM format: `t x y z qx qy qz qw` per line.

#include <string>
#include <vector>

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

/// Re-expresses every pose relative to the first, so the first is at the origin with yaw 0.
Trajectory relativeToFirst(const Trajectory& trajectory);

}  // namespace landscape
