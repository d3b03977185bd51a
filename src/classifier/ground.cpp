#include "landscape/classifier/ground.h"

#include <pcl/point_types.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_perpendicular_plane.h>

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
  // RANSAC on PCL's perpendicular-plane model, then the plane refit to its inliers and the
  // inliers taken again: what pcl::SACSegmentation does with setOptimizeCoefficients, without
  // linking pcl_segmentation (which loads pcl_features and pcl_ml: 25 MB of every process's RSS)
  auto model = std::make_shared<pcl::SampleConsensusModelPerpendicularPlane<pcl::PointXYZ>>(candidates);
  model->setAxis(Eigen::Vector3f::UnitZ());
  model->setEpsAngle(15.0 * M_PI / 180.0);
  pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(model, threshold);
  ransac.setMaxIterations(100);
  if (!ransac.computeModel()) return height;
  pcl::Indices inliers;
  ransac.getInliers(inliers);
  Eigen::VectorXf coarse, plane;
  ransac.getModelCoefficients(coarse);
  model->optimizeModelCoefficients(inliers, coarse, plane);
  model->selectWithinDistance(plane, threshold, inliers);
  if (inliers.size() < 30 || plane.size() != 4) return height;
  Eigen::Vector3f n(plane[0], plane[1], plane[2]);
  float offset = plane[3];
  const float norm = n.norm();
  if (!(norm > 0.0f)) return height;
  // oriented towards the sensor (the origin lies above the ground)
  if (offset < 0.0f) n = -n, offset = -offset;
  for (std::size_t i = 0; i < points.size(); ++i) height[i] = (n.dot(points[i]) + offset) / norm;
  return height;
}

}  // namespace landscape
