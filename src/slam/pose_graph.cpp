#include "landscape/slam/pose_graph.h"

#include <ceres/ceres.h>

#include <array>

namespace landscape {
namespace {

/// Residual of one edge: e = sqrt(I) * (z^-1 (+) P_i^-1 (+) P_j), angle wrapped to (-pi, pi].
struct EdgeResidual {
  Pose2D z;
  Eigen::Matrix3d sqrt_information;

  template <typename T>
  bool operator()(const T* pi, const T* pj, T* residual) const {
    using std::cos;
    using std::sin;
    const T ci = cos(pi[2]), si = sin(pi[2]);
    // P_i^-1 (+) P_j
    const T dx = pj[0] - pi[0], dy = pj[1] - pi[1];
    const T rx = ci * dx + si * dy, ry = -si * dx + ci * dy, rt = pj[2] - pi[2];
    // z^-1 (+) that
    const T cz = T(cos(z.theta)), sz = T(sin(z.theta));
    const T ex = cz * (rx - T(z.x)) + sz * (ry - T(z.y));
    const T ey = -sz * (rx - T(z.x)) + cz * (ry - T(z.y));
    T et = rt - T(z.theta);
    et = atan2(sin(et), cos(et));
    const T e[3] = {ex, ey, et};
    for (int r = 0; r < 3; ++r)
      residual[r] = T(sqrt_information(r, 0)) * e[0] + T(sqrt_information(r, 1)) * e[1] +
                    T(sqrt_information(r, 2)) * e[2];
    return true;
  }
};

}  // namespace

int PoseGraph2D::addPose(const Pose2D& pose) {
  poses_.push_back(pose);
  return static_cast<int>(poses_.size()) - 1;
}

void PoseGraph2D::addEdge(const PoseEdge& edge) { edges_.push_back(edge); }

Pose2D PoseGraph2D::residual(std::size_t e) const {
  const PoseEdge& edge = edges_[e];
  return between(edge.measurement, between(poses_[static_cast<std::size_t>(edge.from)],
                                           poses_[static_cast<std::size_t>(edge.to)]));
}

double PoseGraph2D::chi2(std::size_t e) const {
  const Pose2D r = residual(e);
  const Eigen::Vector3d v(r.x, r.y, normalizeAngle(r.theta));
  return v.dot(edges_[e].information * v);
}

double PoseGraph2D::optimise(int max_iterations, double huber) {
  if (poses_.size() < 2) return 0.0;
  std::vector<std::array<double, 3>> x(poses_.size());
  for (std::size_t i = 0; i < poses_.size(); ++i) x[i] = {poses_[i].x, poses_[i].y, poses_[i].theta};
  ceres::Problem problem;
  for (const auto& e : edges_) {
    if (!e.enabled) continue;
    const Eigen::Matrix3d L = Eigen::LLT<Eigen::Matrix3d>(e.information).matrixU();
    auto* cost = new ceres::AutoDiffCostFunction<EdgeResidual, 3, 3, 3>(new EdgeResidual{e.measurement, L});
    problem.AddResidualBlock(cost, e.loop ? new ceres::HuberLoss(huber) : nullptr,
                             x[static_cast<std::size_t>(e.from)].data(),
                             x[static_cast<std::size_t>(e.to)].data());
  }
  problem.SetParameterBlockConstant(x[0].data());
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.max_num_iterations = max_iterations;
  options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  for (std::size_t i = 0; i < poses_.size(); ++i) poses_[i] = {x[i][0], x[i][1], normalizeAngle(x[i][2])};
  return summary.final_cost;
}

}  // namespace landscape
