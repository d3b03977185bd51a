// 2D SLAM on the static points (see slam2d.h).
#include "landscape/slam/slam2d.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "core/spool.h"
#include "landscape/core/point_index.h"

namespace landscape {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

Eigen::Isometry3d iso(const Pose2D& p) { return toIsometry3d(p); }
Pose2D planar(const Eigen::Isometry3d& T) {
  return {T.translation().x(), T.translation().y(), std::atan2(T.linear()(1, 0), T.linear()(0, 0))};
}

/// Information of a relative pose known to sigma_t (m) and sigma_r (rad).
Eigen::Matrix3d information(double sigma_t, double sigma_r) {
  return Eigen::Vector3d(1 / (sigma_t * sigma_t), 1 / (sigma_t * sigma_t), 1 / (sigma_r * sigma_r))
      .asDiagonal();
}

/// Information of a closure from the registration's Hessian H (left perturbation of the sensor
/// pose in the map frame), moved to a right perturbation of the robot pose P = (R, t) that the
/// pose graph's residual uses: xi_map = A delta with A = [R, (t_y, -t_x)^T; 0 1], I = A^T H A.
/// Then scaled so that its best-known translation direction has sigma_t: the Hessian's shape is
/// kept (a corridor's axis stays weak), its overconfidence (errors are not independent) is not.
Eigen::Matrix3d closureInformation(const RegistrationResult& r, const Pose2D& robot, double sigma_t) {
  const int idx[3] = {3, 4, 2};  // tx, ty, rz in (rx ry rz tx ty tz)
  Eigen::Matrix3d H;
  for (int u = 0; u < 3; ++u)
    for (int v = 0; v < 3; ++v) H(u, v) = r.information(idx[u], idx[v]);
  const double c = std::cos(robot.theta), s = std::sin(robot.theta);
  Eigen::Matrix3d A;
  A << c, -s, robot.y, s, c, -robot.x, 0, 0, 1;
  const Eigen::Matrix3d I = A.transpose() * H * A;
  const double strongest =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(I.topLeftCorner<2, 2>()).eigenvalues()(1);
  if (!(strongest > 0)) return information(sigma_t, sigma_t);
  return I * (1.0 / (sigma_t * sigma_t * strongest)) + 1e-2 * Eigen::Matrix3d::Identity();
}

/// Share of `points` (sensor frame, within max_range) that land within `distance` of `map` when
/// moved by T.
double overlapShare(const std::vector<Eigen::Vector3f>& points, const IndexedScan& map,
                    const Eigen::Isometry3d& T, double distance, double max_range) {
  const Eigen::Isometry3f Tf = T.cast<float>();
  std::size_t in = 0, n = 0;
  for (const auto& p : points) {
    if (p.norm() > max_range) continue;
    ++n;
    in += map.nearest(Tf * p, static_cast<float>(distance)) >= 0 ? 1 : 0;
  }
  return n ? static_cast<double>(in) / static_cast<double>(n) : 0.0;
}

/// Enough static points for a scan match (the front end's and the refinement's rule).
bool enoughPoints(const std::vector<Eigen::Vector3f>& points) { return points.size() >= 20; }

std::vector<Eigen::Vector3f> transformed(const std::vector<Eigen::Vector3f>& pts, const Pose2D& pose) {
  const Eigen::Isometry3f T = iso(pose).cast<float>();
  std::vector<Eigen::Vector3f> out;
  out.reserve(pts.size());
  for (const auto& p : pts) out.push_back(T * p);
  return out;
}

}  // namespace

Slam2D::Slam2D(const SlamParams& params) : params_(params) {}
Slam2D::~Slam2D() = default;

bool Slam2D::spoolPoints(const std::vector<Eigen::Vector3f>& points) {
  if (params_.back_end.refine_keyframes <= 0 || !enoughPoints(points)) return false;
  if (!points_) points_ = std::make_unique<Spool>(std::filesystem::temp_directory_path().string());
  std::vector<float> xy;
  xy.reserve(2 * points.size());
  for (const auto& p : points) {
    xy.push_back(p.x());
    xy.push_back(p.y());
  }
  points_->write(xy.data(), xy.size() * sizeof(float));
  return true;
}

std::vector<Eigen::Vector3f> Slam2D::keyframeMap(std::size_t first, std::size_t last) const {
  std::vector<Eigen::Vector3f> pts;
  for (std::size_t k = first; k <= last && k < keyframes_.size(); ++k) {
    const Keyframe& kf = keyframes_[k];
    const auto moved =
        transformed(kf.points, compose(graph_.poses()[static_cast<std::size_t>(kf.node)], kf.mount));
    pts.insert(pts.end(), moved.begin(), moved.end());
  }
  return voxelDownsample(pts, params_.front_end.submap_voxel);
}

const std::vector<Eigen::Vector3f>& Slam2D::submap() {
  if (!submap_stale_) return submap_;
  const std::size_t first = keyframes_.size() > static_cast<std::size_t>(params_.front_end.submap_keyframes)
                                ? keyframes_.size() - params_.front_end.submap_keyframes
                                : 0;
  submap_ = keyframeMap(first, keyframes_.size() - 1);
  submap_field_.reset();
  submap_index_.reset();
  if (params_.front_end.correlative && !submap_.empty()) {
    CorrelativeParams cs;
    cs.resolution = params_.front_end.resolution;
    cs.sigma = 2 * params_.front_end.resolution;
    cs.max_range = params_.front_end.max_range;
    cs.linear_window = params_.front_end.linear_window;
    cs.angular_window = params_.front_end.angular_window;
    // among equally good poses (a corridor's axis) the one nearest the prediction
    cs.translation_sigma = params_.front_end.linear_window;
    cs.rotation_sigma = params_.front_end.angular_window;
    submap_field_ = std::make_unique<CorrelativeMatcher>(submap_, cs, params_.front_end.linear_window + 0.5);
  }
  submap_stale_ = false;
  return submap_;
}

RegistrationResult Slam2D::matchScan(const std::vector<Eigen::Vector3f>& points,
                                     const Pose2D& predicted_sensor, const Pose2D& step) {
  const std::vector<Eigen::Vector3f>& target = submap();
  Pose2D start = predicted_sensor;
  if (submap_field_) {
    const CorrelativeResult seed = submap_field_->match(points, predicted_sensor);
    if (seed.found) start = seed.pose;
  }
  // the prediction as a prior: odometry noise of this step against points of point_sigma
  PlanarPrior prior;
  const double point_sigma = params_.front_end.point_sigma;
  if (point_sigma > 0) {
    const OdometrySigma sigma = odometrySigma(step);
    prior.pose = iso(predicted_sensor);
    prior.information = information(sigma.translation / point_sigma, sigma.rotation / point_sigma);
  }
  return registerClouds(points, target, params_.front_end.registration, iso(start), prior);
}

void Slam2D::add(const ClassifiedScan& c) {
  // the static points of the scan, in its sensor frame
  std::vector<Eigen::Vector3f> points, all;
  for (std::size_t i = 0; i < c.scan.size(); ++i) {
    const Label l = c.beam_labels[i];
    if (l == Label::Invalid) continue;
    const double a = c.scan.angle(i), r = c.scan.ranges[i];
    const Eigen::Vector3f p(static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a)), 0.0f);
    all.push_back(p);
    if (!(params_.filter && l == Label::Dynamic)) points.push_back(p);
  }
  if (all.size() == points.size()) all.clear();
  const Pose2D mount = between(c.scan.odometry, c.scan.sensor);
  ++summary_.scans;
  if (!started_) {
    started_ = true;
    estimate_ = {};
    keyframes_.push_back(
        {graph_.addPose(estimate_), points, mount, 0.0, c.scan.odometry, summary_.scans - 1, all});
    submap_stale_ = true;
    last_keyframe_estimate_ = estimate_;
    last_odometry_ = c.scan.odometry;
    scans_.push_back({c.scan.timestamp, 0, {}, spoolPoints(points), mount});
    recent_.assign(1, {c.scan.odometry, estimate_, path_});
    return;
  }
  const Pose2D step = between(last_odometry_, c.scan.odometry);
  last_odometry_ = c.scan.odometry;
  path_ += std::hypot(step.x, step.y);
  const Pose2D predicted = compose(estimate_, step);
  // scan-to-submap matching seeded by odometry, with a motion check against it
  const auto t0 = Clock::now();
  bool matched = false;
  if (enoughPoints(points)) {
    const RegistrationResult r = matchScan(points, compose(predicted, mount), step);
    const Pose2D robot = compose(planar(r.T_target_source), inverse(mount));
    // kept when the odometry agrees and the submap supports it, or when it explains clearly more
    // of the scan than the prediction does
    if (r.inlier_ratio >= params_.front_end.min_inlier_ratio) {
      const bool agrees = agreesWithOdometry(robot, c.scan.odometry);
      summary_.motion_checks_failed += agrees ? 0 : 1;
      matched = (agrees && supported(points, r.T_target_source)) ||
                explainsBetter(points, r.T_target_source, compose(predicted, mount));
    }
    if (matched) {
      estimate_ = robot;
      match_fitness_.push_back(r.residual_fitness);
    }
  }
  if (!matched) {
    estimate_ = predicted;
    ++summary_.matches_rejected;
  }
  summary_.match_ms += msSince(t0);
  recent_.push_back({c.scan.odometry, estimate_, path_});
  if (recent_.size() > static_cast<std::size_t>(std::max(1, params_.motion_check.span)))
    recent_.erase(recent_.begin());
  // a new keyframe when the robot has moved enough
  const Pose2D since = between(last_keyframe_estimate_, estimate_);
  if (std::hypot(since.x, since.y) >= params_.front_end.keyframe_distance ||
      std::abs(since.theta) >= params_.front_end.keyframe_angle) {
    const Keyframe& previous = keyframes_.back();
    const int node = graph_.addPose(estimate_);
    graph_.addEdge({previous.node, node,
                    between(graph_.poses()[static_cast<std::size_t>(previous.node)], estimate_),
                    matched ? information(0.02, 0.01) : information(0.1, 0.05), false});
    if (params_.back_end.odometry_constraint)
      graph_.addEdge(odometryEdge(previous.node, node, between(previous.odometry, c.scan.odometry)));
    keyframes_.push_back({node, points, mount, path_, c.scan.odometry, summary_.scans - 1, all});
    submap_stale_ = true;
    last_keyframe_estimate_ = estimate_;
    closeLoops(keyframes_.size() - 1);
    // after a closure the estimate moved with the graph, and the recent poses with it
    const Pose2D moved = compose(graph_.poses()[static_cast<std::size_t>(node)], inverse(estimate_));
    for (Recent& r : recent_) r.estimate = compose(moved, r.estimate);
    estimate_ = graph_.poses()[static_cast<std::size_t>(node)];
    last_keyframe_estimate_ = estimate_;
  }
  const std::size_t kf = keyframes_.size() - 1;
  scans_.push_back({c.scan.timestamp, static_cast<int>(kf),
                    between(graph_.poses()[static_cast<std::size_t>(keyframes_[kf].node)], estimate_),
                    spoolPoints(points), mount});
}

Slam2D::OdometrySigma Slam2D::odometrySigma(const Pose2D& motion) const {
  const double d = std::hypot(motion.x, motion.y);
  return {std::max(0.005, params_.back_end.odometry_translation * std::sqrt(d)),
          std::max(0.002, params_.back_end.odometry_rotation * std::sqrt(d + std::abs(motion.theta)))};
}

bool Slam2D::agreesWithOdometry(const Pose2D& robot, const Pose2D& odometry) const {
  // over one step (the odometry may be wrong over many, fr079 scans 1405-1433) or over the span
  // (it may be wrong for one step, aces scan 1840), both within the one step's bounds
  const OdometrySigma sigma = odometrySigma(between(recent_.back().odometry, odometry));
  const double max_shift =
      std::max(params_.motion_check.translation, params_.motion_check.sigmas * sigma.translation);
  const double max_turn =
      std::max(params_.motion_check.rotation, params_.motion_check.sigmas * sigma.rotation);
  const auto agrees = [&](const Recent& from) {
    const Pose2D disagreement = between(compose(from.estimate, between(from.odometry, odometry)), robot);
    return std::hypot(disagreement.x, disagreement.y) <= max_shift &&
           std::abs(disagreement.theta) <= max_turn;
  };
  const auto first = std::find_if(recent_.begin(), recent_.end(), [&](const Recent& r) {
    return path_ - r.path <= params_.motion_check.span_path;
  });
  return agrees(recent_.back()) || (first != recent_.end() && agrees(*first));
}

const IndexedScan& Slam2D::submapIndex() {
  if (!submap_index_) submap_index_ = std::make_unique<IndexedScan>(submap(), Eigen::Isometry3d::Identity());
  return *submap_index_;
}

double Slam2D::submapShare(const std::vector<Eigen::Vector3f>& points, const Eigen::Isometry3d& T) {
  return overlapShare(points, submapIndex(), T, params_.motion_check.distance,
                      std::numeric_limits<double>::infinity());
}

bool Slam2D::supported(const std::vector<Eigen::Vector3f>& points, const Eigen::Isometry3d& match) {
  if (params_.motion_check.min_share <= 0) return true;
  const bool enough = submapShare(points, match) >= params_.motion_check.min_share;
  summary_.matches_unsupported += enough ? 0 : 1;
  return enough;
}

bool Slam2D::explainsBetter(const std::vector<Eigen::Vector3f>& points, const Eigen::Isometry3d& match,
                            const Pose2D& predicted_sensor) {
  if (params_.motion_check.margin < 0) return false;
  const bool better =
      submapShare(points, match) >= submapShare(points, iso(predicted_sensor)) + params_.motion_check.margin;
  summary_.motion_checks_overruled += better ? 1 : 0;
  return better;
}

PoseEdge Slam2D::odometryEdge(int from, int to, const Pose2D& motion) const {
  const OdometrySigma sigma = odometrySigma(motion);
  return {from, to, motion, information(sigma.translation, sigma.rotation), false};
}

double Slam2D::overlap(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& map,
                       const Eigen::Isometry3d& T) const {
  const IndexedScan index(map, Eigen::Isometry3d::Identity());
  return overlapShare(points, index, T, params_.loop.overlap_distance, params_.loop.max_range);
}

double Slam2D::maxLoopFitness() {
  // the sensor's own scale: how well consecutive scans fit the submap (median so far), in the
  // cost ICP minimises (point-to-line), which sparse samples of a wall do not inflate
  if (match_fitness_.empty()) return params_.loop.max_fitness;
  std::vector<double> f = match_fitness_;
  std::nth_element(f.begin(), f.begin() + static_cast<std::ptrdiff_t>(f.size() / 2), f.end());
  return std::max(params_.loop.max_fitness, params_.loop.fitness_factor * f[f.size() / 2]);
}

double Slam2D::driftPath(std::size_t k, std::size_t j) const {
  // the whole path between the loop's ends: restarting the drift at the last closure (as if it
  // anchored the robot) shrinks the search too much (intel 0.077 -> 0.089 m, aces 0.074 -> 0.090 m)
  return keyframes_[k].path - keyframes_[j].path;
}

double Slam2D::maxLoopWindow(std::size_t k) const {
  return std::min(params_.loop.max_open_window,
                  params_.loop.max_window + params_.loop.drift * (keyframes_[k].path - closed_path_));
}

std::vector<std::size_t> Slam2D::loopCandidates(std::size_t k) const {
  const Keyframe& kf = keyframes_[k];
  const Pose2D here = graph_.poses()[static_cast<std::size_t>(kf.node)];
  std::vector<std::pair<double, std::size_t>> near;
  for (std::size_t j = 0; j + static_cast<std::size_t>(params_.loop.min_separation) < k; ++j) {
    const Pose2D there = graph_.poses()[static_cast<std::size_t>(keyframes_[j].node)];
    const double d = std::hypot(there.x - here.x, there.y - here.y);
    if (d <= params_.loop.search_radius + params_.loop.drift * driftPath(k, j)) near.emplace_back(d, j);
  }
  std::sort(near.begin(), near.end());
  // the nearest first, then the nearest of those at least loop_candidate_spacing keyframes from every pick
  std::vector<std::size_t> picked;
  for (const auto& entry : near) {
    const std::size_t j = entry.second;  // a lambda may not capture a structured binding in C++17
    if (static_cast<int>(picked.size()) >= params_.loop.candidates) break;
    const bool spread = std::all_of(picked.begin(), picked.end(), [&](std::size_t p) {
      return std::abs(static_cast<long>(p) - static_cast<long>(j)) >= params_.loop.candidate_spacing;
    });
    if (spread) picked.push_back(j);
  }
  return picked;
}

Slam2D::LoopTry Slam2D::tryLoop(std::size_t k, std::size_t candidate, bool graph_stale) {
  const Keyframe& kf = keyframes_[k];
  const Pose2D here = graph_.poses()[static_cast<std::size_t>(kf.node)];
  const int best = static_cast<int>(candidate);
  // verify by registering the keyframe against the map around the candidate
  std::vector<Eigen::Vector3f> local = keyframeMap(
      static_cast<std::size_t>(std::max(0, best - 5)),
      static_cast<std::size_t>(std::min(static_cast<int>(k) - params_.loop.min_separation, best + 5)));
  // global search within the pose uncertainty (correlative matching), then ICP from its answer
  const double path = driftPath(k, candidate);
  CorrelativeParams cs;
  cs.resolution = params_.loop.resolution;
  cs.sigma = params_.loop.resolution;
  cs.max_range = params_.loop.max_range;
  cs.linear_window = std::min(maxLoopWindow(k), params_.loop.max_correction + params_.loop.drift * path);
  cs.angular_window = std::min(params_.loop.max_angular_window,
                               params_.loop.angular_window + params_.loop.angular_drift * path);
  cs.min_score = params_.loop.min_score;
  cs.translation_sigma = cs.linear_window;
  cs.rotation_sigma = cs.angular_window;
  const Pose2D sensor_start = compose(here, kf.mount);
  // the field only where the scan can land: around the start, out to the scan's range plus the window
  const double reach = cs.max_range + cs.linear_window;
  local.erase(std::remove_if(local.begin(), local.end(),
                             [&](const Eigen::Vector3f& p) {
                               return std::abs(p.x() - sensor_start.x) > reach ||
                                      std::abs(p.y() - sensor_start.y) > reach;
                             }),
              local.end());
  const CorrelativeMatcher matcher(local, cs);
  const CorrelativeResult found = matcher.match(kf.points, sensor_start);
  if (!found.found) return LoopTry::Rejected;
  const RegistrationResult r =
      registerClouds(kf.points, local, params_.front_end.registration, iso(found.pose));
  const Pose2D closed = compose(planar(r.T_target_source), inverse(kf.mount));
  const Pose2D moved = between(here, closed);
  // closures wait unoptimised (optimise_chi2): one that would move the keyframe far was searched
  // from poses they have not corrected yet (a corridor lets such a search slide along it)
  if (graph_stale && std::hypot(moved.x, moved.y) > params_.loop.max_correction) return LoopTry::Stale;
  // ICP refines the correlative answer; it must not slide away from it (a corridor's axis)
  const Pose2D refined = between(found.pose, planar(r.T_target_source));
  const bool agrees = std::hypot(refined.x, refined.y) <= params_.loop.max_refinement &&
                      std::abs(refined.theta) <= 2 * params_.loop.max_refinement;
  const bool accepted =
      agrees && r.residual_fitness <= maxLoopFitness() && r.inlier_ratio >= params_.loop.min_inlier_ratio;
  if (!accepted) return LoopTry::Rejected;
  // verified on every return, the ones the filter removed too: a closure that only the kept
  // points support (a crowd, or the filter's false removals, left a few of them) is not taken
  if (overlap(kf.all.empty() ? kf.points : kf.all, local, r.T_target_source) < params_.loop.min_overlap)
    return LoopTry::Rejected;
  const int node_j = keyframes_[candidate].node;
  graph_.addEdge({node_j, kf.node, between(graph_.poses()[static_cast<std::size_t>(node_j)], closed),
                  closureInformation(r, closed, params_.loop.sigma), true});
  summary_.closures.push_back(
      {keyframes_[candidate].scan, kf.scan, std::hypot(moved.x, moved.y), std::abs(moved.theta), true});
  return LoopTry::Added;
}

void Slam2D::closeLoops(std::size_t k) {
  const auto t0 = Clock::now();
  const double optimise_ms = summary_.optimise_ms;
  const bool batched = params_.loop.optimise_chi2 > 0.0;
  std::size_t fresh = unchecked_.size();  // this keyframe's closures not yet optimised
  for (std::size_t j : loopCandidates(k)) {
    LoopTry tried = tryLoop(k, j, batched && !unchecked_.empty());
    if (tried == LoopTry::Stale) {  // optimise what waits, then search again from its poses
      optimiseAndCheck(k);
      fresh = 0;
      tried = tryLoop(k, j, false);
    }
    if (tried == LoopTry::Added) {
      ++summary_.loops_accepted;
      unchecked_.push_back({graph_.edges().size() - 1, summary_.closures.size() - 1});
    } else {
      ++summary_.loops_rejected;
    }
  }
  summary_.loop_ms += msSince(t0) - (summary_.optimise_ms - optimise_ms);
  if (fresh == unchecked_.size()) return;
  // closures the graph agrees with wait, until their summed chi2 passes optimise_chi2 (their
  // chi2 holds until the next optimisation: no pose they join moves before it)
  double waiting_chi2 = 0.0;
  for (const auto& waiting : unchecked_) waiting_chi2 += graph_.chi2(waiting.first);
  if (waiting_chi2 <= params_.loop.optimise_chi2) {
    closed_path_ = keyframes_[k].path;
    return;
  }
  optimiseAndCheck(k);
}

void Slam2D::optimiseAndCheck(std::size_t k) {
  // consistency with the other constraints: optimise, then drop the closures added since the last
  // optimisation that the graph cannot agree with (chi2 beyond loop_max_chi2) and optimise again
  // without them
  const auto t1 = Clock::now();
  const std::vector<Pose2D> before = graph_.poses();
  graph_.optimise(30, 1.0);
  ++summary_.optimisations;
  bool dropped = false;
  const std::size_t node_k = static_cast<std::size_t>(keyframes_[k].node);
  for (const auto& [edge, closure] : unchecked_) {
    const Pose2D off = graph_.residual(edge);
    if (graph_.chi2(edge) <= params_.loop.max_chi2 && std::hypot(off.x, off.y) <= params_.loop.max_residual) {
      if (static_cast<std::size_t>(graph_.edges()[edge].to) == node_k) closed_path_ = keyframes_[k].path;
      continue;
    }
    graph_.disableEdge(edge);
    --summary_.loops_accepted;
    ++summary_.loops_inconsistent;
    summary_.closures[closure].kept = false;
    dropped = true;
  }
  unchecked_.clear();
  if (dropped) {
    graph_.setPoses(before);
    graph_.optimise(30, 1.0);
    ++summary_.optimisations;
  }
  summary_.optimise_ms += msSince(t1);
}

Trajectory Slam2D::finish() {
  const auto t0 = Clock::now();
  graph_.optimise(50, 1.0);
  summary_.optimise_ms += msSince(t0);
  summary_.keyframes = keyframes_.size();
  const auto t1 = Clock::now();
  // each scan refined onto the optimised keyframes around its own (one map for each keyframe's scans)
  const auto reach = static_cast<std::size_t>(std::max(0, params_.back_end.refine_keyframes));
  std::vector<Eigen::Vector3f> map;
  int map_of = -1;
  if (points_) points_->rewind();
  Trajectory out;
  for (const auto& s : scans_) {
    const Pose2D kf =
        graph_.poses()[static_cast<std::size_t>(keyframes_[static_cast<std::size_t>(s.keyframe)].node)];
    Pose2D pose = compose(kf, s.offset);
    if (s.refinable) {
      const std::vector<Eigen::Vector3f> points = spooledPoints();
      if (map_of != s.keyframe) {
        const auto k = static_cast<std::size_t>(s.keyframe);
        map = keyframeMap(k > reach ? k - reach : 0, k + reach);
        map_of = s.keyframe;
      }
      pose = refine(s, points, pose, map);
    }
    out.push_back({s.t, pose});
  }
  summary_.refine_ms += msSince(t1);
  return relativeToFirst(out);
}

std::vector<Eigen::Vector3f> Slam2D::spooledPoints() {
  std::vector<std::uint8_t> record;
  if (!points_->read(record)) throw std::logic_error("Slam2D: the scan points spool ended early");
  std::vector<float> xy(record.size() / sizeof(float));
  std::memcpy(xy.data(), record.data(), xy.size() * sizeof(float));
  std::vector<Eigen::Vector3f> points;
  points.reserve(xy.size() / 2);
  for (std::size_t i = 0; i + 1 < xy.size(); i += 2) points.emplace_back(xy[i], xy[i + 1], 0.0f);
  return points;
}

Pose2D Slam2D::refine(const ScanRef& scan, const std::vector<Eigen::Vector3f>& points, const Pose2D& pose,
                      const std::vector<Eigen::Vector3f>& map) const {
  const BackEndParams& b = params_.back_end;
  // point_sigma 0 turns off the front end's prior, not the refinement's
  const double point_sigma =
      params_.front_end.point_sigma > 0 ? params_.front_end.point_sigma : FrontEndParams{}.point_sigma;
  const Pose2D sensor = compose(pose, scan.mount);
  PlanarPrior prior;
  prior.pose = iso(sensor);
  prior.information = information(b.refine_translation / point_sigma, b.refine_rotation / point_sigma);
  const RegistrationResult r =
      registerClouds(points, map, params_.front_end.registration, iso(sensor), prior);
  if (r.inlier_ratio < params_.front_end.min_inlier_ratio) return pose;
  const Pose2D refined = compose(planar(r.T_target_source), inverse(scan.mount));
  const Pose2D moved = between(pose, refined);
  const bool near =
      std::hypot(moved.x, moved.y) <= b.refine_max_move && std::abs(moved.theta) <= b.refine_max_move;
  return near ? refined : pose;
}

}  // namespace landscape
