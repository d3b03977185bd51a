#include "landscape/classifier/ground.h"

#include <pcl/ModelCoefficients.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace landscape {

std::vector<std::uint8_t> groundMask(const std::vector<Eigen::Vector3f>& points, double threshold) {
  const std::vector<float> heights = groundHeights(points, threshold);
  std::vector<std::uint8_t> ground(points.size(), 0);
  for (std::size_t i = 0; i < points.size(); ++i)
    ground[i] = std::abs(heights[i]) <= static_cast<float>(threshold) ? 1 : 0;
  return ground;
}

std::vector<float> groundHeights(const std::vector<Eigen::Vector3f>& points, double threshold) {
  std::vector<float> height(points.size(), std::numeric_limits<float>::quiet_NaN());
  // candidates: the lowest band of the points below the sensor (within 0.5 m of their 2nd
  // percentile height), so that a car roof or a table under the sensor cannot pass for the
  // ground; thinned to at most 5e3
  std::vector<float> below_sensor;
  for (const auto& p : points)
    if (p.z() < -0.3f) below_sensor.push_back(p.z());
  if (below_sensor.size() < 50) return height;
  const auto low = below_sensor.begin() + static_cast<std::ptrdiff_t>(below_sensor.size() / 50);
  std::nth_element(below_sensor.begin(), low, below_sensor.end());
  const float band = *low + 0.5f;
  std::size_t below = 0;
  for (const auto& p : points) below += p.z() < band;
  const std::size_t step = std::max<std::size_t>(1, below / 5000);
  auto candidates = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  std::size_t seen = 0;
  for (const auto& p : points)
    if (p.z() < band && seen++ % step == 0) candidates->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  pcl::SACSegmentation<pcl::PointXYZ> segmentation;
  segmentation.setOptimizeCoefficients(true);
  segmentation.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
  segmentation.setAxis(Eigen::Vector3f::UnitZ());
  segmentation.setEpsAngle(15.0 * M_PI / 180.0);
  segmentation.setMethodType(pcl::SAC_RANSAC);
  segmentation.setMaxIterations(100);
  segmentation.setDistanceThreshold(threshold);
  segmentation.setInputCloud(candidates);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients plane;
  segmentation.segment(inliers, plane);
  if (inliers.indices.size() < 30 || plane.values.size() != 4) return height;
  Eigen::Vector3f n(plane.values[0], plane.values[1], plane.values[2]);
  float offset = plane.values[3];
  const float norm = n.norm();
  if (!(norm > 0.0f)) return height;
  // oriented towards the sensor (the origin lies above the ground)
  if (offset < 0.0f) n = -n, offset = -offset;
  for (std::size_t i = 0; i < points.size(); ++i) height[i] = (n.dot(points[i]) + offset) / norm;
  return height;
}

}  // namespace landscape
