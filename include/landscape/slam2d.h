#pragma once
/// \file slam2d.h  2D SLAM on the static points: scan-to-submap matching seeded by odometry,
/// keyframes, loop closures verified by registration, an SE(2) pose graph in Ceres.

#include <vector>

#include "landscape/pose_graph.h"
#include "landscape/registration.h"
#include "landscape/scan_classifier.h"
#include "landscape/trajectory.h"

namespace landscape {

struct SlamParams {
  bool filter = true;                 ///< false: every point static (the baseline)
  double keyframe_distance = 0.3;     ///< m travelled before a new keyframe
  double keyframe_angle = 0.2;        ///< rad turned before a new keyframe
  int submap_keyframes = 15;          ///< keyframes in the local submap
  double submap_voxel = 0.05;         ///< m
  RegistrationSettings registration = [] {
    RegistrationSettings s;
    s.method = RegistrationMethod::Plane;
    s.planar = true;
    s.max_distance = 0.5;
    s.neighbours = 8;
    s.max_iterations = 30;
    s.huber = 0.1;
    return s;
  }();
  double min_inlier_ratio = 0.5;      ///< a scan match needs this share of points matched
  double motion_check_translation = 0.25;  ///< m a match may disagree with odometry (per step) ...
  double motion_check_rotation = 0.15;     ///< ... rad; beyond, odometry is used instead
  double loop_search_radius = 2.5;    ///< m, plus loop_drift of the path since the candidate
  int loop_min_separation = 40;       ///< keyframes between a loop's two ends
  double loop_max_fitness = 0.003;    ///< m^2 mean squared residual of an accepted closure
  double loop_min_inlier_ratio = 0.75;
  double loop_max_correction = 0.3;   ///< m a closure may move the pose, plus loop_drift of the path between
  double loop_drift = 0.03;           ///< share of the path between a loop's ends it may have drifted
};

struct SlamSummary {
  std::size_t scans = 0, keyframes = 0, matches_rejected = 0;
  std::size_t loops_accepted = 0, loops_rejected = 0;
  double classify_ms = 0, match_ms = 0, loop_ms = 0, optimise_ms = 0;
};

/// \brief Feed classified scans in order; finish() closes loops, optimises and returns the
/// trajectory (one pose per scan, robot base, first at the origin with yaw 0).
class Slam2D {
public:
  explicit Slam2D(const SlamParams& params);
  void add(const ClassifiedScan& scan);
  Trajectory finish();
  const SlamSummary& summary() const { return summary_; }

private:
  struct Keyframe {
    int node;                            // pose graph node
    std::vector<Eigen::Vector3f> points; // static points in the keyframe's sensor frame
    Pose2D mount;                        // sensor in the robot frame
    double path;                         // m travelled when taken
  };
  struct ScanRef {
    double t;
    int keyframe;   // index into keyframes_
    Pose2D offset;  // robot pose relative to that keyframe's robot pose
  };
  /// The static points of the last submap_keyframes keyframes, in the map frame, downsampled.
  std::vector<Eigen::Vector3f> submap() const;
  void tryLoop(std::size_t keyframe);

  SlamParams params_;
  SlamSummary summary_;
  PoseGraph2D graph_;
  std::vector<Keyframe> keyframes_;
  std::vector<ScanRef> scans_;
  Pose2D last_odometry_, estimate_, last_keyframe_estimate_;
  double path_ = 0.0;
  bool started_ = false;
};

}  // namespace landscape
