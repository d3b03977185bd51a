#include "landscape/core/point_index.h"

#include <cmath>
#include <limits>
#include <nanoflann.hpp>

namespace landscape {

namespace {
/// nanoflann's dataset adaptor over a vector of Eigen points.
struct Points {
  const std::vector<Eigen::Vector3f>* points;
  std::size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return (*points)[i][static_cast<int>(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using Tree3 = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Points>, Points, 3,
                                                  std::uint32_t>;
}  // namespace

struct IndexedScan::Tree {
  Points adaptor;
  Tree3 index;
  explicit Tree(const std::vector<Eigen::Vector3f>* p)
      : adaptor{p}, index(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {}
};

IndexedScan::IndexedScan(std::vector<Eigen::Vector3f> points, const Eigen::Isometry3d& pose)
    : sensor_(std::move(points)), pose_(pose) {
  odometry_.reserve(sensor_.size());
  const Eigen::Isometry3f T = pose.cast<float>();
  for (const auto& p : sensor_) odometry_.push_back(T * p);
  tree_ = std::make_unique<Tree>(&odometry_);
}

IndexedScan::~IndexedScan() = default;

int IndexedScan::nearest(const Eigen::Vector3f& query, float radius) const {
  return nearest(query, radius, -1);
}

int IndexedScan::nearest(const Eigen::Vector3f& query, float radius, int hint) const {
  if (odometry_.empty()) return -1;
  std::uint32_t index = 0;
  float distance_sq = 0.0f;
  nanoflann::KNNResultSet<float, std::uint32_t> result(1);
  result.init(&index, &distance_sq);
  // the gate as the starting worst distance: the search prunes every branch beyond it (a point
  // exactly at the gate still counts)
  float bound = radius * radius;
  if (hint >= 0 && static_cast<std::size_t>(hint) < odometry_.size())
    // (a margin over the rounding of nanoflann's own sum: the hint itself must stay in the search)
    bound =
        std::min(bound, (odometry_[static_cast<std::size_t>(hint)] - query).squaredNorm() * 1.001f + 1e-12f);
  distance_sq = std::nextafter(bound, std::numeric_limits<float>::infinity());
  tree_->index.findNeighbors(result, query.data(), nanoflann::SearchParams());
  if (result.size() == 0) return -1;
  return static_cast<int>(index);
}

const std::vector<float>& IndexedScan::spacing() const {
  if (spacing_.size() == odometry_.size()) return spacing_;
  spacing_.assign(odometry_.size(), 0.0f);
  std::uint32_t index[3];
  float distance_sq[3];
  for (std::size_t i = 0; i < odometry_.size(); ++i) {
    const std::size_t found = tree_->index.knnSearch(odometry_[i].data(), 3, index, distance_sq);
    spacing_[i] = found > 0 ? std::sqrt(distance_sq[found - 1]) : 0.0f;  // [0] is the point itself
  }
  return spacing_;
}

void IndexedScan::nearestK(const Eigen::Vector3f& query, std::size_t k, std::vector<int>& out) const {
  k = std::min(k, odometry_.size());
  std::vector<std::uint32_t> index(k);
  std::vector<float> distance_sq(k);
  const std::size_t found = tree_->index.knnSearch(query.data(), k, index.data(), distance_sq.data());
  out.assign(index.begin(), index.begin() + static_cast<std::ptrdiff_t>(found));
}

void IndexedScan::within(const Eigen::Vector3f& query, float radius, std::vector<int>& out) const {
  out.clear();
  std::vector<std::pair<std::uint32_t, float>> matches;
  tree_->index.radiusSearch(query.data(), radius * radius, matches, nanoflann::SearchParams(32, 0.0f, false));
  for (const auto& m : matches) out.push_back(static_cast<int>(m.first));
}

}  // namespace landscape
