#pragma once
/// \file lidar.h  A spinning LiDAR's beams (rings, columns, elevation range): named presets, and
/// detection from a frame's own points.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "landscape/io/cloud_io.h"

namespace landscape {

/// \brief The beams of a spinning LiDAR, for the filter's range images: `rings` rows from
/// elevation_min to elevation_max (rad) and `columns` per revolution. rings 0: no range image.
struct LidarBeams {
  std::size_t rings = 0;
  std::size_t columns = 0;
  double elevation_min = 0.0;  ///< rad, the lowest ring
  double elevation_max = 0.0;  ///< rad, the highest ring
};

/// The beams assumed when none are given or detected: a 32-ring, 1024-column sensor from -25 to
/// +15 deg (the classifier's and the 3D simulator's default).
constexpr LidarBeams kDefaultLidarBeams{32, 1024, -25.0 * 3.14159265358979323846 / 180.0,
                                        15.0 * 3.14159265358979323846 / 180.0};

/// Names of the presets lidarPreset() knows, "auto" (detectLidarBeams) and "none" first.
std::vector<std::string> lidarNames();
/// The datasheet beams of a named LiDAR (vlp16, hdl32, hdl64, os1-64, os1-128; "none": no range
/// image), or nothing for an unknown name or "auto".
std::optional<LidarBeams> lidarPreset(const std::string& name);

/// Points of a frame that detection needs to say anything (fewer: no range image).
constexpr std::size_t kLidarDetectionMinPoints = 2000;
/// Two returns whose elevations differ by more than this (rad, 0.12 deg) lie on different rings:
/// a ring's returns share one laser's elevation (range noise is along the ray), the closest rings
/// of the sensors above are 0.33 deg apart (HDL-64's upper block).
constexpr double kRingGap = 0.12 * 3.14159265358979323846 / 180.0;

/// \brief The beams of the LiDAR that recorded `sensor_frame` (points in the sensor frame, 2 m
/// or farther). The rings are the clusters of the returns' elevations (each holding at least 0.1 %
/// of them, each narrower than half the rings' spacing), the elevation range their lowest and
/// highest, the columns 2 pi over the median azimuth step within the fullest ring. Where the
/// elevations are smeared (KITTI's HDL-64: a tilted mount, lasers off the centre), the rings are
/// the azimuth wraps of the frame's order (its files hold ring after ring), the range the lowest
/// and highest of the rings' median elevations, the columns from the azimuth steps in that order. rings 0
/// when the points show no ring structure (fewer than kLidarDetectionMinPoints returns, fewer than 4 or more
/// than 256 rings).
LidarBeams detectLidarBeams(const Cloud& sensor_frame);

}  // namespace landscape
