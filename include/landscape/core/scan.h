#pragma once
/// \file scan.h  One planar laser scan as the readers deliver it (metres, radians).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "landscape/core/pose.h"

namespace landscape {

/// Largest |x| or |y| of a pose a reader accepts (m); a larger one is an input error.
constexpr double kMaxCoordinate = 1e6;

/// \brief One 2D laser scan in the sensor's own polar frame plus the poses it was taken at.
///
/// Beam `i` points at `angle(i) = angle_min + i * angle_increment` in the sensor frame
/// (counterclockwise, 0 = straight ahead). Beams without a return have `hit[i] == 0`;
/// their range is kept as read, but they are not points.
struct Scan {
  std::size_t index = 0;          ///< 0-based scan index in file order
  std::size_t line = 0;           ///< 1-based line of the file the scan came from
  double timestamp = 0.0;         ///< seconds; the scan index when the format has no time
  Pose2D odometry;                ///< robot base in the odometry frame
  Pose2D sensor;                  ///< laser in the odometry frame
  float angle_min = 0.0f;         ///< angle of beam 0 in the sensor frame (rad)
  float angle_increment = 0.0f;   ///< angle between consecutive beams (rad)
  float range_max = 0.0f;         ///< the scanner's no-return reading (m)
  std::vector<float> ranges;      ///< one per beam (m)
  std::vector<std::uint8_t> hit;  ///< 1 where the beam has a return

  std::size_t size() const { return ranges.size(); }
  float angle(std::size_t i) const { return angle_min + static_cast<float>(i) * angle_increment; }
  bool hasReturn(std::size_t i) const { return hit[i] != 0; }
  std::size_t returnCount() const {
    std::size_t n = 0;
    for (auto h : hit) n += h;
    return n;
  }
};

/// Beam step of a scanner with `beams` beams over 180 degrees: an odd count includes both
/// ends (181 beams: 1 deg), an even count does not (180 beams: 1 deg, 360: 0.5 deg).
inline double halfCircleBeamStep(std::size_t beams) {
  const std::size_t intervals = (beams % 2 == 1) ? beams - 1 : beams;
  return intervals == 0 ? 0.0 : M_PI / static_cast<double>(intervals);
}

}  // namespace landscape
