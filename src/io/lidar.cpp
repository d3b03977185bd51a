#include "landscape/io/lidar.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace landscape {
namespace {

constexpr double kDegree = M_PI / 180.0;

/// Returns nearer than this (m) are left out of the detection: the vehicle's own body.
constexpr double kMinDetectionRange = 2.0;

const std::map<std::string, LidarBeams>& presets() {
  // datasheet vertical fields of view; columns per revolution at 10 Hz
  static const std::map<std::string, LidarBeams> table = {
      {"none", {0, 0, 0.0, 0.0}},
      {"vlp16", {16, 1800, -15.0 * kDegree, 15.0 * kDegree}},
      {"hdl32", {32, 2170, -30.67 * kDegree, 10.67 * kDegree}},
      {"hdl64", {64, 2048, -24.9 * kDegree, 2.0 * kDegree}},
      {"os1-64", {64, 1024, -22.5 * kDegree, 22.5 * kDegree}},
      {"os1-128", {128, 1024, -22.5 * kDegree, 22.5 * kDegree}}};
  return table;
}

/// Median of `v` (0 for none).
double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

std::vector<std::string> lidarNames() {
  std::vector<std::string> names = {"auto", "none"};
  for (const auto& entry : presets())
    if (entry.first != "none") names.push_back(entry.first);
  return names;
}

std::optional<LidarBeams> lidarPreset(const std::string& name) {
  const auto it = presets().find(name);
  if (it == presets().end()) return std::nullopt;
  return it->second;
}

namespace {

struct Return {
  double elevation, azimuth;
  std::size_t order;  ///< index in the frame
};

/// Rings as clusters of elevations: runs without a gap wider than kRingGap, each with 0.1 % of the
/// returns, and each much narrower than the spacing of the rings (else the elevations are smeared,
/// a tilted or motion-corrected sensor, and say nothing). Empty when they do not form rings.
std::vector<std::pair<std::size_t, std::size_t>> elevationRings(const std::vector<Return>& sorted) {
  const std::size_t min_ring = std::max<std::size_t>(1, sorted.size() / 1000);
  std::vector<std::pair<std::size_t, std::size_t>> rings;  // [first, last)
  std::size_t first = 0;
  for (std::size_t i = 1; i <= sorted.size(); ++i) {
    if (i < sorted.size() && sorted[i].elevation - sorted[i - 1].elevation <= kRingGap) continue;
    if (i - first >= min_ring) rings.emplace_back(first, i);
    first = i;
  }
  if (rings.size() < 4 || rings.size() > 256) return {};
  const double spacing = (sorted[rings.back().first].elevation - sorted[rings.front().first].elevation) /
                         static_cast<double>(rings.size() - 1);
  for (const auto& [a, b] : rings)
    if (sorted[b - 1].elevation - sorted[a].elevation > 0.5 * spacing) return {};
  return rings;
}

/// Returns a ring must hold to count, when the rings come from the frame's order.
constexpr std::size_t kMinOrderRing = 100;

/// Rings from the frame's order: a frame stored ring after ring (KITTI's velodyne files) wraps
/// round in azimuth once per ring; a wrap within kMinOrderRing returns of the last one is the seam
/// of the same ring. Each ring's elevation is the median of its returns'. Empty when the order
/// shows fewer than 4 or more than 256 rings.
std::vector<double> orderRingElevations(const std::vector<Return>& in_order) {
  std::vector<double> elevations, ring;
  for (std::size_t i = 0; i < in_order.size(); ++i) {
    const bool wrap = i > 0 && std::abs(in_order[i].azimuth - in_order[i - 1].azimuth) > M_PI;
    if (wrap && ring.size() >= kMinOrderRing) {
      elevations.push_back(median(ring));
      ring.clear();
    }
    ring.push_back(in_order[i].elevation);
  }
  if (ring.size() >= kMinOrderRing) elevations.push_back(median(ring));
  if (elevations.size() < 4 || elevations.size() > 256) return {};
  return elevations;
}

/// 2 pi over the median azimuth step between returns next to each other in the frame's order.
std::size_t orderColumns(const std::vector<Return>& in_order) {
  std::vector<double> steps;
  for (std::size_t i = 1; i < in_order.size(); ++i) {
    const double step = std::abs(in_order[i].azimuth - in_order[i - 1].azimuth);
    if (step > 0.0 && step < M_PI) steps.push_back(step);
  }
  const double step = median(steps);
  return step > 0.0 ? static_cast<std::size_t>(std::clamp(std::lround(2.0 * M_PI / step), 64L, 8192L)) : 0;
}

}  // namespace

LidarBeams detectLidarBeams(const Cloud& sensor_frame) {
  std::vector<Return> returns;
  returns.reserve(sensor_frame.size());
  for (std::size_t i = 0; i < sensor_frame.size(); ++i) {
    const auto& p = sensor_frame[i];
    const double horizontal = std::hypot(p.x, p.y);
    if (!std::isfinite(horizontal) || !std::isfinite(p.z) || std::hypot(horizontal, p.z) < kMinDetectionRange)
      continue;
    returns.push_back({std::atan2(p.z, horizontal), std::atan2(p.y, p.x), i});
  }
  LidarBeams beams;
  if (returns.size() < kLidarDetectionMinPoints) return beams;
  std::vector<Return> sorted = returns;
  std::sort(sorted.begin(), sorted.end(),
            [](const Return& a, const Return& b) { return a.elevation < b.elevation; });
  const auto rings = elevationRings(sorted);
  if (!rings.empty()) {
    // the rings' own elevations, and the columns from the fullest ring taken in azimuth order
    const auto mean = [&](const std::pair<std::size_t, std::size_t>& r) {
      double sum = 0.0;
      for (std::size_t i = r.first; i < r.second; ++i) sum += sorted[i].elevation;
      return sum / static_cast<double>(r.second - r.first);
    };
    const auto fullest = *std::max_element(rings.begin(), rings.end(), [](const auto& a, const auto& b) {
      return a.second - a.first < b.second - b.first;
    });
    std::vector<Return> ring(sorted.begin() + static_cast<std::ptrdiff_t>(fullest.first),
                             sorted.begin() + static_cast<std::ptrdiff_t>(fullest.second));
    std::sort(ring.begin(), ring.end(),
              [](const Return& a, const Return& b) { return a.azimuth < b.azimuth; });
    beams.rings = rings.size();
    beams.columns = orderColumns(ring);
    beams.elevation_min = mean(rings.front());
    beams.elevation_max = mean(rings.back());
  } else {
    // smeared elevations: the rings from the frame's order
    const std::vector<double> elevations = orderRingElevations(returns);
    if (elevations.empty()) return beams;
    beams.rings = elevations.size();
    beams.columns = orderColumns(returns);
    beams.elevation_min = *std::min_element(elevations.begin(), elevations.end());
    beams.elevation_max = *std::max_element(elevations.begin(), elevations.end());
  }
  if (beams.rings == 0 || beams.columns == 0 || !(beams.elevation_max > beams.elevation_min))
    return LidarBeams{};
  return beams;
}

}  // namespace landscape
