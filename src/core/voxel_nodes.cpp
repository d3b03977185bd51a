#include "landscape/core/voxel_nodes.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "landscape/core/flat_key_map.h"

namespace landscape {

std::uint64_t voxelKey(const Eigen::Vector3f& p, double resolution) {
  auto axis = [resolution](float v) {
    const double i = std::floor(static_cast<double>(v) / resolution) + (1 << 20);
    return static_cast<std::uint64_t>(std::clamp(i, 0.0, static_cast<double>((1 << 21) - 1)));
  };
  return axis(p.x()) | axis(p.y()) << 21 | axis(p.z()) << 42;
}

VoxelNodes voxelNodes(const std::vector<Eigen::Vector3f>& sensor_points, const Eigen::Isometry3d& pose,
                      double voxel) {
  if (!(voxel > 0)) throw std::invalid_argument("voxelNodes: the voxel size must be positive");
  const Eigen::Isometry3f T = pose.cast<float>();
  VoxelNodes nodes;
  nodes.node_of_point.resize(sensor_points.size());
  FlatKeyMap<int> node_of_key(sensor_points.size() / 4 + 16);
  std::vector<Eigen::Vector3d> sums;
  std::vector<int> counts;
  for (std::size_t i = 0; i < sensor_points.size(); ++i) {
    const auto [node, added] =
        node_of_key.tryEmplace(voxelKey(T * sensor_points[i], voxel), static_cast<int>(sums.size()));
    if (added) {
      sums.emplace_back(Eigen::Vector3d::Zero());
      counts.push_back(0);
    }
    sums[static_cast<std::size_t>(*node)] += sensor_points[i].cast<double>();
    ++counts[static_cast<std::size_t>(*node)];
    nodes.node_of_point[i] = *node;
  }
  nodes.sensor_points.reserve(sums.size());
  for (std::size_t n = 0; n < sums.size(); ++n)
    nodes.sensor_points.push_back((sums[n] / counts[n]).cast<float>());
  return nodes;
}

}  // namespace landscape
