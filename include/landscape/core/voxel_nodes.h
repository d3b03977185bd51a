#pragma once
/// \file voxel_nodes.h  A cloud reduced to one classification node per voxel (METHOD.md 5:
/// "nodes at voxel or cluster level"), so that a 3D scan of 1e5 points is classified on a few
/// thousand nodes and every point takes its node's label.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace landscape {

/// Key of the voxel of edge `resolution` holding `p`: 21 bits per axis (+-1e6 voxels, +-52 km at
/// 5 cm; farther points share the border voxels). `p` must be finite.
std::uint64_t voxelKey(const Eigen::Vector3f& p, double resolution);

/// \brief One node per occupied voxel of a grid fixed in the common (odometry) frame, so that
/// every scan of a window cuts a static surface into the same cells.
struct VoxelNodes {
  std::vector<Eigen::Vector3f> sensor_points;  ///< each node at the centroid of its points, sensor frame
  std::vector<int> node_of_point;              ///< for every input point, its node
};

/// The nodes of `sensor_points` (sensor frame; `pose` maps them into the common frame) on a grid
/// of edge `voxel` (m, > 0). Node order follows the first point of each voxel.
VoxelNodes voxelNodes(const std::vector<Eigen::Vector3f>& sensor_points, const Eigen::Isometry3d& pose,
                      double voxel);

}  // namespace landscape
