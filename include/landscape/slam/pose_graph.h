#pragma once
/// \file pose_graph.h  An SE(2) pose graph optimised with Ceres: odometry, scan-match and
/// loop-closure constraints with information matrices and a robust loss.

#include <Eigen/Core>
#include <vector>

#include "landscape/core/pose.h"

namespace landscape {

/// \brief A relative-pose constraint: pose `to` seen from pose `from` is `measurement`.
struct PoseEdge {
  int from = 0, to = 0;
  Pose2D measurement;
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();  ///< (x, y, theta)
  bool loop = false;
  bool enabled = true;  ///< false: kept for the record, left out of the optimisation
};

/// \brief Poses and constraints; optimise() moves every pose but the first.
class PoseGraph2D {
 public:
  int addPose(const Pose2D& pose);
  void addEdge(const PoseEdge& edge);
  const std::vector<Pose2D>& poses() const { return poses_; }
  const std::vector<PoseEdge>& edges() const { return edges_; }
  Pose2D& pose(int i) { return poses_[static_cast<std::size_t>(i)]; }
  void setPoses(const std::vector<Pose2D>& poses) { poses_ = poses; }
  void disableEdge(std::size_t e) { edges_[e].enabled = false; }

  /// Squared Mahalanobis error of edge e at the current poses:
  /// Edge e's residual r = z^-1 (+) P_from^-1 (+) P_to at the current poses.
  Pose2D residual(std::size_t e) const;
  /// chi2 = r^T I r of residual(e) (the residual optimise() minimises).
  double chi2(std::size_t e) const;

  /// Minimises sum_e rho(|| sqrt(I_e) (z_e^-1 (+) P_from^-1 (+) P_to) ||^2) with a Huber loss
  /// of width `huber` (in units of standard deviations) on loop closures. Returns the final cost.
  double optimise(int max_iterations = 50, double huber = 1.0);

 private:
  std::vector<Pose2D> poses_;
  std::vector<PoseEdge> edges_;
};

}  // namespace landscape
