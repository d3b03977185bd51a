#pragma once
/// \file point_index.h  A scan's points with a nanoflann KD-tree, in the odometry frame.
///
/// nanoflann answers exact 1-NN queries about 12x faster per query than pcl::KdTreeFLANN on this
/// machine (FLANN opens an OpenMP region per call); tests/benchmarks/bench_kdtree measures both.

#include <Eigen/Geometry>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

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
  /// The same, with a point near `query` (`hint`, -1 for none, e.g. the last query's nearest
  /// point): its distance bounds the search from the start, so less of the tree is visited.
  int nearest(const Eigen::Vector3f& query, float radius, int hint) const;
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

/// A 64-bit fingerprint of float data (a cache key: clouds with the same bits get the same value,
/// and any change of a coordinate changes it with probability 1 - 2^-64 for practical purposes).
/// Each pair of 32-bit words is mixed in as in MurmurHash3's 64-bit finaliser steps.
class CloudFingerprint {
 public:
  void add(const float* values, std::size_t count) {
    for (std::size_t i = 0; i < count; i += 2) {  // two 32-bit words to a 64-bit one
      std::uint32_t word[2] = {0, 0};
      std::memcpy(word, values + i, (i + 1 < count ? 2 : 1) * sizeof(std::uint32_t));
      add(std::uint64_t{word[0]} | std::uint64_t{word[1]} << 32);
    }
  }
  /// Word n goes into lane n % 4: four independent multiply chains, which the CPU overlaps (one
  /// chain is bound by its multiplies' latency: a 64 x 2048 frame's window hashed 3 M points).
  void add(std::uint64_t word) {
    std::uint64_t& h = h_[n_++ & 3];
    h ^= word * 0x9e3779b97f4a7c15ULL;
    h = (h << 31 | h >> 33) * 0xff51afd7ed558ccdULL;
  }
  std::uint64_t value() const {
    std::uint64_t h = n_;
    for (const std::uint64_t lane : h_) {
      h ^= lane;
      h = (h << 31 | h >> 33) * 0xff51afd7ed558ccdULL;
    }
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53ULL;
    return h ^ (h >> 33);
  }

 private:
  std::uint64_t h_[4] = {0x243f6a8885a308d3ULL, 0x13198a2e03707344ULL, 0xa4093822299f31d0ULL,
                         0x082efa98ec4e6c89ULL};
  std::uint64_t n_ = 0;
};

}  // namespace landscape
