#pragma once
/// \file point_index.h  A scan's points with a nanoflann KD-tree, in the odometry frame.
///
/// nanoflann answers exact 1-NN queries about 12x faster per query than pcl::KdTreeFLANN on this
/// machine (FLANN opens an OpenMP region per call); tests/benchmarks/bench_kdtree measures both.

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Geometry>

namespace landscape {

/// \brief One scan of a classification window: points in the sensor frame, the sensor pose,
/// and the same points in the odometry frame behind a KD-tree (built once, reused by every
/// window the scan belongs to).
class IndexedScan {
public:
  /// `points` in the sensor frame; `pose` maps the sensor frame into the odometry frame.
  IndexedScan(std::vector<Eigen::Vector3f> points, const Eigen::Isometry3d& pose);
  ~IndexedScan();
  IndexedScan(const IndexedScan&) = delete;
  IndexedScan& operator=(const IndexedScan&) = delete;

  const std::vector<Eigen::Vector3f>& sensorPoints() const { return sensor_; }
  const std::vector<Eigen::Vector3f>& odometryPoints() const { return odometry_; }
  const Eigen::Isometry3d& pose() const { return pose_; }
  /// A second estimate of the sensor pose, from scan matching (the pose when none was set): the
  /// classifier's window alignment also starts from it and keeps the start that fits better.
  const Eigen::Isometry3d& matchedPose() const { return has_matched_pose_ ? matched_pose_ : pose_; }
  void setMatchedPose(const Eigen::Isometry3d& pose) {
    matched_pose_ = pose;
    has_matched_pose_ = true;
  }
  std::size_t size() const { return sensor_.size(); }

  /// Index of the nearest point (odometry frame) within `radius`, or -1.
  int nearest(const Eigen::Vector3f& query, float radius) const;
  /// \brief The scan's beam geometry, for visibility tests. A planar scan (rows = 1): beam i points
  /// at angle_min + i * angle_increment in the sensor's x-y plane and measured `ranges[i]`
  /// (infinity for no return). A spinning 3D LiDAR (rows > 1): a range image, pixel (row, column)
  /// at elevation elevation_min + row * elevation_increment and azimuth angle_min + column *
  /// angle_increment, `ranges[row * columns + column]` the nearest return in it (3D range).
  struct Beams {
    float angle_min = 0.0f, angle_increment = 0.0f;
    std::size_t rows = 1;
    float elevation_min = 0.0f, elevation_increment = 0.0f;
    std::vector<float> ranges;
    std::size_t columns() const { return ranges.size() / rows; }
  };
  void setBeams(Beams beams) { beams_ = std::move(beams); }
  /// Empty when the scan has no beam geometry (a plain cloud).
  const Beams& beams() const { return beams_; }
  bool hasBeams() const { return !beams_.ranges.empty(); }

  /// Local sampling distance of every point: set by the caller (2D scans: the gap to the
  /// neighbouring beams on the same surface), else the distance to the second-nearest other
  /// point, computed on first use.
  const std::vector<float>& spacing() const;
  void setSpacing(std::vector<float> spacing) {
    spacing_ = std::move(spacing);
    surface_spacing_ = true;
  }
  /// The spacing was set by the caller from the beams' surfaces (it says how a surface is sampled,
  /// also at grazing incidence), not the fallback distance to the second-nearest point.
  bool surfaceSpacing() const { return surface_spacing_; }
  /// Indices of the `k` nearest points (odometry frame), nearest first.
  void nearestK(const Eigen::Vector3f& query, std::size_t k, std::vector<int>& out) const;
  /// Indices of the points within `radius` of `query` (odometry frame).
  void within(const Eigen::Vector3f& query, float radius, std::vector<int>& out) const;

private:
  struct Tree;
  std::vector<Eigen::Vector3f> sensor_, odometry_;
  Eigen::Isometry3d pose_;
  Eigen::Isometry3d matched_pose_ = Eigen::Isometry3d::Identity();
  bool has_matched_pose_ = false;
  std::unique_ptr<Tree> tree_;
  mutable std::vector<float> spacing_;
  bool surface_spacing_ = false;
  Beams beams_;
};

}  // namespace landscape
