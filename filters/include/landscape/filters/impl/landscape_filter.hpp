#pragma once
// Implementation of landscape::LandscapeFilter (included by landscape_filter.h with
// PCL_NO_PRECOMPILE, and by filters/src/landscape_filter.cpp for the precompiled point types).

#include <cmath>
#include <limits>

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
std::shared_ptr<IndexedScan> LandscapeFilter<PointT>::index(const PointCloud& cloud, std::vector<int>& cloud_index) const {
  std::vector<Eigen::Vector3f> points;
  cloud_index.clear();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const PointT& p = cloud[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    points.emplace_back(p.x, p.y, p.z);
    cloud_index.push_back(static_cast<int>(i));
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = cloud.sensor_origin_.template head<3>().template cast<double>();
  pose.linear() = cloud.sensor_orientation_.template cast<double>().normalized().toRotationMatrix();
  auto scan = std::make_shared<IndexedScan>(points, pose);
  if (beam_count_ > 0) {
    IndexedScan::Beams beams;
    beams.angle_min = beam_angle_min_;
    beams.angle_increment = beam_angle_increment_;
    beams.ranges.assign(beam_count_, std::numeric_limits<float>::infinity());
    for (const auto& p : points) {
      const long b = std::lround((std::atan2(p.y(), p.x()) - beam_angle_min_) / beam_angle_increment_);
      if (b >= 0 && b < static_cast<long>(beam_count_))
        beams.ranges[static_cast<std::size_t>(b)] = std::min(beams.ranges[static_cast<std::size_t>(b)], std::hypot(p.x(), p.y()));
    }
    scan->setBeams(std::move(beams));
  }
  return scan;
}

template <typename PointT>
void LandscapeFilter<PointT>::applyFilter(pcl::Indices& indices) {
  indices.clear();
  removed_indices_->clear();
  result_ = WindowResult();
  if (!(params_.gate_radius > 0.0) || !(params_.consistency_floor >= 0.0) || !(params_.margin > 0.0)) {
    PCL_ERROR("[%s::applyFilter] The gate radius and margin must be positive and the consistency floor non-negative.\n",
              getClassName().c_str());
    return;
  }
  if (!offsets_.empty() && offsets_.size() != window_.size()) {
    PCL_ERROR("[%s::applyFilter] %zu window offsets for %zu window clouds.\n", getClassName().c_str(), offsets_.size(),
              window_.size());
    return;
  }
  std::vector<int> reference_index;
  const std::shared_ptr<IndexedScan> reference = index(*input_, reference_index);
  // cloud index -> position among the finite points
  std::vector<int> position(input_->size(), -1);
  for (std::size_t k = 0; k < reference_index.size(); ++k) position[static_cast<std::size_t>(reference_index[k])] = static_cast<int>(k);
  std::vector<int> query, query_cloud_index;
  for (const auto i : *indices_) {
    const int k = position[static_cast<std::size_t>(i)];
    if (k < 0) {
      if (extract_removed_indices_) removed_indices_->push_back(i);  // NaN policy: never returned
      continue;
    }
    query.push_back(k);
    query_cloud_index.push_back(static_cast<int>(i));
  }
  // The window, reusing the clouds indexed by an earlier call.
  std::map<const PointCloud*, std::shared_ptr<IndexedScan>> kept;
  std::vector<const IndexedScan*> window;
  std::vector<int> unused;
  for (const auto& cloud : window_) {
    if (!cloud) continue;
    auto found = cache_.find(cloud.get());
    std::shared_ptr<IndexedScan> scan = found != cache_.end() ? found->second : index(*cloud, unused);
    kept[cloud.get()] = scan;
    window.push_back(scan.get());
  }
  cache_ = std::move(kept);
  std::vector<int> offsets = getWindowOffsets();
  offsets.resize(window.size());
  if (query.empty()) return;
  result_ = classifyWindow(*reference, window, offsets, params_, query);
  for (std::size_t q = 0; q < query.size(); ++q) {
    const bool dynamic = result_.labels[q] == Label::Dynamic;
    if (dynamic == negative_) indices.push_back(query_cloud_index[q]);
    else if (extract_removed_indices_) removed_indices_->push_back(query_cloud_index[q]);
  }
}

}  // namespace landscape

#define PCL_INSTANTIATE_LandscapeFilter(T) template class landscape::LandscapeFilter<T>;
