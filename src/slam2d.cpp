// 2D SLAM on the static points (see slam2d.h).
#include "landscape/slam2d.h"

#include <chrono>
#include <cmath>

namespace landscape {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

Eigen::Isometry3d iso(const Pose2D& p) { return toIsometry3d(p); }
Pose2D planar(const Eigen::Isometry3d& T) {
  return {T.translation().x(), T.translation().y(), std::atan2(T.linear()(1, 0), T.linear()(0, 0))};
}

/// Information of a relative pose known to sigma_t (m) and sigma_r (rad).
Eigen::Matrix3d information(double sigma_t, double sigma_r) {
  return Eigen::Vector3d(1 / (sigma_t * sigma_t), 1 / (sigma_t * sigma_t), 1 / (sigma_r * sigma_r)).asDiagonal();
}

std::vector<Eigen::Vector3f> transformed(const std::vector<Eigen::Vector3f>& pts, const Pose2D& pose) {
  const Eigen::Isometry3f T = iso(pose).cast<float>();
  std::vector<Eigen::Vector3f> out;
  out.reserve(pts.size());
  for (const auto& p : pts) out.push_back(T * p);
  return out;
}

}  // namespace

Slam2D::Slam2D(const SlamParams& params) : params_(params) {}

std::vector<Eigen::Vector3f> Slam2D::submap() const {
  std::vector<Eigen::Vector3f> pts;
  const std::size_t first = keyframes_.size() > static_cast<std::size_t>(params_.submap_keyframes) ? keyframes_.size() - params_.submap_keyframes : 0;
  for (std::size_t k = first; k < keyframes_.size(); ++k) {
    const Keyframe& kf = keyframes_[k];
    const auto moved = transformed(kf.points, compose(graph_.poses()[static_cast<std::size_t>(kf.node)], kf.mount));
    pts.insert(pts.end(), moved.begin(), moved.end());
  }
  return voxelDownsample(pts, params_.submap_voxel);
}

void Slam2D::add(const ClassifiedScan& c) {
  // the static points of the scan, in its sensor frame
  std::vector<Eigen::Vector3f> points;
  for (std::size_t i = 0; i < c.scan.size(); ++i) {
    const Label l = c.beam_labels[i];
    if (l == Label::Invalid || (params_.filter && l == Label::Dynamic)) continue;
    const double a = c.scan.angle(i), r = c.scan.ranges[i];
    points.emplace_back(static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a)), 0.0f);
  }
  const Pose2D mount = between(c.scan.odometry, c.scan.sensor);
  ++summary_.scans;
  if (!started_) {
    started_ = true;
    estimate_ = {};
    keyframes_.push_back({graph_.addPose(estimate_), points, mount, 0.0});
    last_keyframe_estimate_ = estimate_;
    last_odometry_ = c.scan.odometry;
    scans_.push_back({c.scan.timestamp, 0, {}});
    return;
  }
  const Pose2D step = between(last_odometry_, c.scan.odometry);
  last_odometry_ = c.scan.odometry;
  path_ += std::hypot(step.x, step.y);
  const Pose2D predicted = compose(estimate_, step);
  // scan-to-submap matching seeded by odometry, with a motion check against it
  const auto t0 = Clock::now();
  bool matched = false;
  if (points.size() >= 20) {
    const RegistrationResult r = registerClouds(points, submap(), params_.registration, iso(compose(predicted, mount)));
    const Pose2D robot = compose(planar(r.T_target_source), inverse(mount));
    const Pose2D disagreement = between(predicted, robot);
    matched = r.inlier_ratio >= params_.min_inlier_ratio && std::hypot(disagreement.x, disagreement.y) <= params_.motion_check_translation &&
              std::abs(disagreement.theta) <= params_.motion_check_rotation;
    if (matched) estimate_ = robot;
  }
  if (!matched) {
    estimate_ = predicted;
    ++summary_.matches_rejected;
  }
  summary_.match_ms += msSince(t0);
  // a new keyframe when the robot has moved enough
  const Pose2D since = between(last_keyframe_estimate_, estimate_);
  if (std::hypot(since.x, since.y) >= params_.keyframe_distance || std::abs(since.theta) >= params_.keyframe_angle) {
    const Keyframe& previous = keyframes_.back();
    const int node = graph_.addPose(estimate_);
    graph_.addEdge({previous.node, node, between(graph_.poses()[static_cast<std::size_t>(previous.node)], estimate_),
                    matched ? information(0.02, 0.01) : information(0.1, 0.05), false});
    keyframes_.push_back({node, points, mount, path_});
    last_keyframe_estimate_ = estimate_;
    tryLoop(keyframes_.size() - 1);
    estimate_ = graph_.poses()[static_cast<std::size_t>(node)];  // after a closure the estimate moved with the graph
    last_keyframe_estimate_ = estimate_;
  }
  const std::size_t kf = keyframes_.size() - 1;
  scans_.push_back({c.scan.timestamp, static_cast<int>(kf), between(graph_.poses()[static_cast<std::size_t>(keyframes_[kf].node)], estimate_)});
}

void Slam2D::tryLoop(std::size_t k) {
  const auto t0 = Clock::now();
  const Keyframe& kf = keyframes_[k];
  const Pose2D here = graph_.poses()[static_cast<std::size_t>(kf.node)];
  int best = -1;
  double best_distance = 1e9;
  for (std::size_t j = 0; j + static_cast<std::size_t>(params_.loop_min_separation) < k; ++j) {
    const Pose2D there = graph_.poses()[static_cast<std::size_t>(keyframes_[j].node)];
    const double d = std::hypot(there.x - here.x, there.y - here.y);
    if (d <= params_.loop_search_radius + params_.loop_drift * (kf.path - keyframes_[j].path) && d < best_distance) {
      best_distance = d;
      best = static_cast<int>(j);
    }
  }
  if (best < 0) {
    summary_.loop_ms += msSince(t0);
    return;
  }
  // verify by registering the keyframe against the map around the candidate
  std::vector<Eigen::Vector3f> local;
  for (int j = std::max(0, best - 5); j <= std::min(static_cast<int>(k) - params_.loop_min_separation, best + 5); ++j) {
    const Keyframe& other = keyframes_[static_cast<std::size_t>(j)];
    const auto moved = transformed(other.points, compose(graph_.poses()[static_cast<std::size_t>(other.node)], other.mount));
    local.insert(local.end(), moved.begin(), moved.end());
  }
  RegistrationSettings coarse = params_.registration;
  coarse.max_distance = 1.5;
  RegistrationResult r = registerClouds(kf.points, voxelDownsample(local, params_.submap_voxel), coarse, iso(compose(here, kf.mount)));
  r = registerClouds(kf.points, voxelDownsample(local, params_.submap_voxel), params_.registration, r.T_target_source);
  const Pose2D closed = compose(planar(r.T_target_source), inverse(kf.mount));
  const double correction = std::hypot(closed.x - here.x, closed.y - here.y);
  const bool accepted = r.fitness <= params_.loop_max_fitness && r.inlier_ratio >= params_.loop_min_inlier_ratio &&
                        correction <= params_.loop_max_correction + params_.loop_drift * (kf.path - keyframes_[static_cast<std::size_t>(best)].path);
  if (accepted) {
    const int node_j = keyframes_[static_cast<std::size_t>(best)].node;
    graph_.addEdge({node_j, kf.node, between(graph_.poses()[static_cast<std::size_t>(node_j)], closed), information(0.03, 0.015), true});
    ++summary_.loops_accepted;
    summary_.loop_ms += msSince(t0);
    const auto t1 = Clock::now();
    graph_.optimise(30, 1.0);
    summary_.optimise_ms += msSince(t1);
  } else {
    ++summary_.loops_rejected;
    summary_.loop_ms += msSince(t0);
  }
}

Trajectory Slam2D::finish() {
  const auto t0 = Clock::now();
  graph_.optimise(50, 1.0);
  summary_.optimise_ms += msSince(t0);
  summary_.keyframes = keyframes_.size();
  Trajectory out;
  for (const auto& s : scans_) {
    const Pose2D kf = graph_.poses()[static_cast<std::size_t>(keyframes_[static_cast<std::size_t>(s.keyframe)].node)];
    out.push_back({s.t, compose(kf, s.offset)});
  }
  return relativeToFirst(out);
}

}  // namespace landscape
