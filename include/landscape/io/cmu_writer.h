#pragma once
/// \file cmu_writer.h  Writes CMU 16-833 log lines (centimetres, radians), as the real logs.

#include <string>
#include <vector>

#include "landscape/core/pose.h"

namespace landscape {

/// `O x y theta ts`: the robot's odometry pose (x, y written in cm).
void appendCmuOdometry(std::string& log, const Pose2D& odometry, double t);

/// `L x y theta xl yl thetal r1..r180 ts`: robot and laser poses, ranges in whole centimetres.
void appendCmuScan(std::string& log, const Pose2D& odometry, const Pose2D& laser,
                   const std::vector<double>& ranges, double t);

}  // namespace landscape
