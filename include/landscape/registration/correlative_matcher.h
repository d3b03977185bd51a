#pragma once
/// \file correlative_matcher.h  Correlative scan matching in 2D (Olson 2009, "Real-time correlative
/// scan matching"; branch and bound as in Hess et al. 2016, Cartographer): the pose within a
/// search window that maximises the mean likelihood of a scan's points on a likelihood field of a
/// target map. Unlike ICP it does not need a start inside the basin of convergence, which is what
/// loop closure after strong drift needs.

#include <Eigen/Core>
#include <vector>

#include "landscape/core/pose.h"

namespace landscape {

struct CorrelativeParams {
  double resolution = 0.05;    ///< m, cell size of the likelihood field
  double sigma = 0.05;         ///< m, L(d) = exp(-d^2 / (2 sigma^2)) at distance d from the nearest map point
  double linear_window = 1.0;  ///< m, the search covers +- this in x and y around the start
  double angular_window = 0.3;  ///< rad, +- this around the start's heading
  double max_range = 20.0;      ///< m, scan points farther from the sensor are not used
  double min_score = 0.0;       ///< poses scoring below this are not reported (prunes the search)
  /// Prior on the correction (0: none): the score is multiplied by
  /// exp(-|dt|^2 / (2 translation_sigma^2) - dtheta^2 / (2 rotation_sigma^2)), so that among
  /// equally good poses (a corridor seen along its axis) the one nearest the start wins.
  double translation_sigma = 0.0;  ///< m
  double rotation_sigma = 0.0;     ///< rad
};

struct CorrelativeResult {
  Pose2D pose;         ///< the best pose of the scan's frame in the target frame
  double score = 0.0;  ///< mean likelihood of the scan's points at that pose, in [0, 1], times the prior
  bool found = false;  ///< false when no pose in the window reached min_score
  std::size_t evaluated = 0;  ///< (rotation, translation) nodes scored, all levels
};

/// \brief A likelihood field of target points with a pyramid of max-pooled copies for branch and
/// bound. Build once per target, match many scans.
class CorrelativeMatcher {
 public:
  /// `target`: map points (x, y used). The field covers their bounding box plus `margin`.
  CorrelativeMatcher(const std::vector<Eigen::Vector3f>& target, const CorrelativeParams& settings,
                     double margin = 1.0);

  /// Best pose of `scan` (points in its own frame) within the window around `start`:
  /// argmax over (dx, dy, dtheta) of (1/N) sum_i L(R(theta0 + dtheta) p_i + t0 + (dx, dy)),
  /// translations on the field's cells, rotations in steps of resolution / max range.
  /// Branch and bound gives the same answer as `exhaustive`.
  CorrelativeResult match(const std::vector<Eigen::Vector3f>& scan, const Pose2D& start) const;
  /// The same maximisation by scoring every node (for tests and benchmarks).
  CorrelativeResult matchExhaustive(const std::vector<Eigen::Vector3f>& scan, const Pose2D& start) const;

  /// Likelihood at a map position (0 outside the field).
  double likelihood(double x, double y) const;

 private:
  struct Rotated {
    double dtheta;
    std::vector<Eigen::Vector2i> cells;  // the scan's points at this rotation, as cells of the field
    Eigen::Vector2i min_cell{0, 0}, max_cell{-1, -1};  // their bounding box
  };
  std::vector<Rotated> rotations(const std::vector<Eigen::Vector3f>& scan, const Pose2D& start) const;
  /// Mean over the points of level h of the pyramid at cell offset (ox, oy).
  double score(const Rotated& r, int h, int ox, int oy) const;
  float at(int h, int x, int y) const;
  /// The prior factor's largest value over a block of 2^h offsets from (ox, oy) at rotation dtheta.
  double prior(int h, int ox, int oy, double dtheta) const;

  CorrelativeParams settings_;
  double origin_x_ = 0, origin_y_ = 0;
  int width_ = 0, height_ = 0, window_cells_ = 0, levels_ = 1;
  std::vector<std::vector<float>> pyramid_;  // level h: max of level 0 over [x, x + 2^h) x [y, y + 2^h)
};

}  // namespace landscape
