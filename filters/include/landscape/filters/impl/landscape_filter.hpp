#pragma once
// Implementation of landscape::LandscapeFilter (included by landscape_filter.h with
// PCL_NO_PRECOMPILE, and by filters/src/landscape_filter.cpp for the precompiled point types).

#include <algorithm>
#include <cmath>
#include <limits>

#include "landscape/classifier/ground.h"
#include "landscape/core/voxel_nodes.h"
#include "landscape/filters/landscape_filter.h"

namespace landscape {

template <typename PointT>
std::vector<int> LandscapeFilter<PointT>::getWindowOffsets() const {
  if (!offsets_.empty()) return offsets_;
  std::vector<int> offsets(window_.size());
  for (std::size_t a = 0; a < offsets.size(); ++a) offsets[a] = -static_cast<int>(a + 1);
  return offsets;
}

template <typename PointT>
typename LandscapeFilter<PointT>::CacheKey LandscapeFilter<PointT>::cacheKey(const PointCloud& cloud) {
  CloudFingerprint f;
  f.add(cloud.sensor_origin_.data(), 4);
  f.add(cloud.sensor_orientation_.coeffs().data(), 4);
  f.add(static_cast<std::uint64_t>(cloud.size()));
  for (const PointT& p : cloud) f.add(p.data, 3);
  return {&cloud, f.value()};
}

template <typename PointT>
std::shared_ptr<const typename LandscapeFilter<PointT>::Indexed> LandscapeFilter<PointT>::index(
    const PointCloud& cloud) const {
  auto indexed = std::make_shared<Indexed>();
  std::vector<int>& cloud_index = indexed->cloud_index;
  std::vector<int>& node_of_point = indexed->node_of_point;
  std::vector<Eigen::Vector3f> points;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const PointT& p = cloud[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    points.emplace_back(p.x, p.y, p.z);
    cloud_index.push_back(static_cast<int>(i));
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = cloud.sensor_origin_.template head<3>().template cast<double>();
  pose.linear() = cloud.sensor_orientation_.template cast<double>().normalized().toRotationMatrix();
  // the beam geometry from every return (before any reduction to voxel nodes)
  IndexedScan::Beams beams = beam_count_ > 0   ? planarBeams(points)
                             : image_rows_ > 0 ? rangeImage(points)
                                               : IndexedScan::Beams();
  // ground points are no nodes
  if (ground_threshold_ > 0.0) {
    std::vector<float> height = groundHeights(points, ground_threshold_);
    std::vector<Eigen::Vector3f> above;
    std::vector<int> position(points.size(), -1);
    for (std::size_t i = 0; i < points.size(); ++i)
      if (!(std::abs(height[i]) <= static_cast<float>(ground_threshold_))) {
        position[i] = static_cast<int>(above.size());
        above.push_back(points[i]);
      }
    points = std::move(above);
    node_of_point = std::move(position);
    indexed->ground_height = std::move(height);
  } else {
    node_of_point.resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) node_of_point[i] = static_cast<int>(i);
  }
  if (node_voxel_ > 0.0) {
    const VoxelNodes nodes = voxelNodes(points, pose, node_voxel_);
    for (int& n : node_of_point)
      if (n >= 0) n = nodes.node_of_point[static_cast<std::size_t>(n)];
    points = nodes.sensor_points;
  }
  auto scan = std::make_shared<IndexedScan>(std::move(points), pose);
  if (node_voxel_ > 0.0) {
    // a node's centroid moves within its voxel as the scans sample it differently
    // (up to a face diagonal, sqrt(2) voxel, on a surface cut by sparse rings): that is its
    // sampling distance at least, which the slide bounds take half of
    std::vector<float> spacing = scan->spacing();
    for (float& d : spacing) d = std::max(d, static_cast<float>(node_voxel_ * M_SQRT2));
    scan->setSpacing(std::move(spacing));
  }
  if (!beams.ranges.empty()) scan->setBeams(std::move(beams));
  indexed->scan = std::move(scan);
  return indexed;
}

template <typename PointT>
bool LandscapeFilter<PointT>::onDynamicNode(const IndexedScan& reference, const Eigen::Vector3f& sensor_point,
                                            float height, const std::vector<int>& query_of_node) const {
  if (!(height >= static_cast<float>(kGroundContactHeight))) return false;
  // the lowest node of what stands there lies within a voxel diagonal of its foot (without node
  // voxels, the points are their own nodes: the diagonal of the 15 cm ground band)
  const float radius = static_cast<float>(std::max(node_voxel_, kDefaultGroundThreshold) * std::sqrt(3.0));
  const int n =
      reference.nearest((reference.pose() * sensor_point.cast<double>()).template cast<float>(), radius);
  if (n < 0) return false;
  const int q = query_of_node[static_cast<std::size_t>(n)];
  return q >= 0 && result_.labels[static_cast<std::size_t>(q)] == Label::Dynamic;
}

template <typename PointT>
IndexedScan::Beams LandscapeFilter<PointT>::planarBeams(const std::vector<Eigen::Vector3f>& points) const {
  IndexedScan::Beams beams;
  beams.angle_min = beam_angle_min_;
  beams.angle_increment = beam_angle_increment_;
  beams.ranges.assign(beam_count_, std::numeric_limits<float>::infinity());
  for (const auto& p : points) {
    const long b = std::lround((std::atan2(p.y(), p.x()) - beam_angle_min_) / beam_angle_increment_);
    if (b >= 0 && b < static_cast<long>(beam_count_))
      beams.ranges[static_cast<std::size_t>(b)] =
          std::min(beams.ranges[static_cast<std::size_t>(b)], std::hypot(p.x(), p.y()));
  }
  return beams;
}

template <typename PointT>
IndexedScan::Beams LandscapeFilter<PointT>::rangeImage(const std::vector<Eigen::Vector3f>& points) const {
  IndexedScan::Beams image;
  image.rows = image_rows_;
  image.angle_min = 0.0f;
  image.angle_increment = 2.0f * static_cast<float>(M_PI) / static_cast<float>(image_columns_);
  image.elevation_min = image_elevation_min_;
  image.elevation_increment = image_elevation_increment_;
  image.ranges.assign(image_rows_ * image_columns_, std::numeric_limits<float>::infinity());
  const long columns = static_cast<long>(image_columns_);
  for (const auto& p : points) {
    long col = std::lround(std::atan2(p.y(), p.x()) / image.angle_increment);
    col = ((col % columns) + columns) % columns;
    const long row = std::lround((std::atan2(p.z(), std::hypot(p.x(), p.y())) - image.elevation_min) /
                                 image.elevation_increment);
    if (row < 0 || row >= static_cast<long>(image_rows_)) continue;
    float& range = image.ranges[static_cast<std::size_t>(row * columns + col)];
    range = std::min(range, p.norm());
  }
  return image;
}

template <typename PointT>
void LandscapeFilter<PointT>::applyFilter(pcl::Indices& indices) {
  indices.clear();
  removed_indices_->clear();
  result_ = WindowResult();
  evidence_.assign(input_->size(), Evidence::None);
  if (!(params_.gate_radius > 0.0) || !(params_.consistency_floor >= 0.0) || !(params_.margin > 0.0)) {
    PCL_ERROR(
        "[%s::applyFilter] The gate radius and margin must be positive and the consistency floor "
        "non-negative.\n",
        getClassName().c_str());
    return;
  }
  if (!(node_voxel_ >= 0.0)) {
    PCL_ERROR("[%s::applyFilter] The node voxel must be non-negative.\n", getClassName().c_str());
    return;
  }
  if (!offsets_.empty() && offsets_.size() != window_.size()) {
    PCL_ERROR("[%s::applyFilter] %zu window offsets for %zu window clouds.\n", getClassName().c_str(),
              offsets_.size(), window_.size());
    return;
  }
  // The input and the window, reusing the clouds indexed by the last call (same address, pose and
  // points): a stream's input was in the last window, and its window is mostly the last one.
  std::map<CacheKey, std::shared_ptr<const Indexed>> kept;
  auto indexOf = [&](const PointCloud& cloud) {
    const CacheKey key = cacheKey(cloud);
    const auto found = cache_.find(key);
    return kept[key] = found != cache_.end() ? found->second : index(cloud);
  };
  const std::shared_ptr<const Indexed> input = indexOf(*input_);
  const IndexedScan* reference = input->scan.get();
  const std::vector<int>& reference_index = input->cloud_index;
  const std::vector<int>& reference_node = input->node_of_point;
  const std::vector<float>& reference_height = input->ground_height;
  // cloud index -> its node (kNotFinite, kGround) and its height above the ground plane
  constexpr int kGround = -1, kNotFinite = -2;
  std::vector<int> node_of(input_->size(), kNotFinite);
  // (heights only with ground segmentation, the only source of ground points)
  std::vector<float> height_of(reference_height.empty() ? 0 : input_->size(),
                               std::numeric_limits<float>::quiet_NaN());
  for (std::size_t k = 0; k < reference_index.size(); ++k) {
    node_of[static_cast<std::size_t>(reference_index[k])] = reference_node[k];
    if (!height_of.empty()) height_of[static_cast<std::size_t>(reference_index[k])] = reference_height[k];
  }
  // the nodes holding the requested points are classified (query), each once
  std::vector<int> query, query_of_node(reference->size(), -1);
  for (const auto i : *indices_) {
    const int n = node_of[static_cast<std::size_t>(i)];
    if (n < 0) continue;
    if (query_of_node[static_cast<std::size_t>(n)] < 0) {
      query_of_node[static_cast<std::size_t>(n)] = static_cast<int>(query.size());
      query.push_back(n);
    }
  }
  std::vector<const IndexedScan*> window;
  for (const auto& cloud : window_)
    if (cloud) window.push_back(indexOf(*cloud)->scan.get());
  cache_ = std::move(kept);
  std::vector<int> offsets = getWindowOffsets();
  offsets.resize(window.size());
  if (!query.empty()) result_ = classifyWindow(*reference, window, offsets, params_, query);
  // every requested point in cloud order: NaN never returned, ground static (but a mover's foot),
  // the rest its node's label
  for (const auto i : *indices_) {
    const int n = node_of[static_cast<std::size_t>(i)];
    bool dynamic = true;
    if (n == kGround) {
      const PointT& p = (*input_)[static_cast<std::size_t>(i)];
      dynamic = !query.empty() && onDynamicNode(*reference, Eigen::Vector3f(p.x, p.y, p.z),
                                                height_of[static_cast<std::size_t>(i)], query_of_node);
      evidence_[static_cast<std::size_t>(i)] = dynamic ? Evidence::GroundContact : Evidence::Ground;
    } else if (n >= 0) {
      const auto q = static_cast<std::size_t>(query_of_node[static_cast<std::size_t>(n)]);
      dynamic = result_.labels[q] == Label::Dynamic;
      evidence_[static_cast<std::size_t>(i)] = result_.evidence[q];
    }
    if (n != kNotFinite && dynamic == negative_)
      indices.push_back(i);
    else if (extract_removed_indices_)
      removed_indices_->push_back(i);
  }
}

}  // namespace landscape

#define PCL_INSTANTIATE_LandscapeFilter(T) template class landscape::LandscapeFilter<T>;
