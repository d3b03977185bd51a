#pragma once
/// \file ground.h  The ground under a 3D LiDAR: the dominant plane below the sensor.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace landscape {

/// Default distance (m) from the ground plane within which a point is ground.
constexpr double kDefaultGroundThreshold = 0.15;
/// A ground point this far (m) or more above the plane (5 sigma of the simulated LiDAR's range
/// noise, and above the roughness of a paved road) may be the foot or wheel of what stands on it.
constexpr double kGroundContactHeight = 0.05;

/// \brief Marks the ground points of a scan (sensor frame, z up, the sensor roughly level): the
/// plane within 15 degrees of horizontal that holds the most of the lowest points (within 0.5 m
/// of the 2nd percentile height of those 0.3 m or more below the sensor; PCL's RANSAC with its
/// fixed seed: the same input gives the same plane), fitted on at most 5e3 of them;
/// every point within `threshold` of it is ground. No plane (too few points below): none is.
std::vector<std::uint8_t> groundMask(const std::vector<Eigen::Vector3f>& points,
                                     double threshold = kDefaultGroundThreshold);

/// \brief The signed height of every point above the ground plane groundMask fits (positive on
/// the sensor's side; NaN for every point when there is no plane): a point is ground when
/// |height| <= threshold.
std::vector<float> groundHeights(const std::vector<Eigen::Vector3f>& points,
                                 double threshold = kDefaultGroundThreshold);

}  // namespace landscape
