#pragma once
/// \file scan_cloud.h  Scans as PCL clouds in the sensor frame, with the sensor pose attached.

#include <pcl/point_cloud.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "landscape/core/point_types.h"
#include "landscape/core/scan.h"

namespace landscape {

/// \brief Unit beam directions (cos a_i, sin a_i) of a scan geometry, computed once per thread
/// and reused while the geometry (beam count, first angle, step) stays the same.
inline const std::vector<Eigen::Vector2f>& beamDirections(const Scan& scan) {
  thread_local std::vector<Eigen::Vector2f> directions;
  thread_local float angle_min = 0.0f, angle_increment = 0.0f;
  if (directions.size() != scan.size() || angle_min != scan.angle_min ||
      angle_increment != scan.angle_increment) {
    directions.resize(scan.size());
    for (std::size_t i = 0; i < scan.size(); ++i) {
      const double a = scan.angle(i);
      directions[i] = Eigen::Vector2f(static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a)));
    }
    angle_min = scan.angle_min;
    angle_increment = scan.angle_increment;
  }
  return directions;
}

/// \brief Converts a scan into a cloud in the sensor frame (z = 0).
///
/// Beam i with range r becomes (r cos a_i, r sin a_i, 0), a_i = scan.angle(i). Beams without a
/// return are not points. If `PointT` has a `beam` field (landscape::BeamPoint) it receives the
/// beam index. `sensor_origin_` / `sensor_orientation_` are the sensor pose in the odometry
/// frame, so PCD's VIEWPOINT and PCL's own tools carry the pose. `header.seq` is the scan index,
/// `header.stamp` the timestamp in microseconds.
template <typename PointT>
void scanToCloud(const Scan& scan, pcl::PointCloud<PointT>& cloud) {
  const auto& directions = beamDirections(scan);
  cloud.clear();
  cloud.reserve(scan.returnCount());
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (!scan.hasReturn(i)) continue;
    PointT p;
    p.x = scan.ranges[i] * directions[i].x();
    p.y = scan.ranges[i] * directions[i].y();
    p.z = 0.0f;
    if constexpr (pcl::traits::has_field<PointT, pcl::fields::beam>::value)
      p.beam = static_cast<std::uint32_t>(i);
    if constexpr (pcl::traits::has_field<PointT, pcl::fields::intensity>::value) p.intensity = 0.0f;
    cloud.push_back(p);
  }
  cloud.width = static_cast<std::uint32_t>(cloud.size());
  cloud.height = 1;
  cloud.is_dense = true;
  cloud.sensor_origin_ = sensorOrigin(scan.sensor);
  cloud.sensor_orientation_ = sensorOrientation(scan.sensor);
  cloud.header.seq = static_cast<std::uint32_t>(scan.index);
  cloud.header.stamp = static_cast<std::uint64_t>(std::llround(std::max(0.0, scan.timestamp) * 1e6));
}

/// \brief The sensor pose a cloud carries, as a 3D rigid transform (sensor -> odometry frame).
template <typename PointT>
Eigen::Isometry3d sensorPose(const pcl::PointCloud<PointT>& cloud) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = cloud.sensor_origin_.template head<3>().template cast<double>();
  T.linear() = cloud.sensor_orientation_.template cast<double>().toRotationMatrix();
  return T;
}

}  // namespace landscape
