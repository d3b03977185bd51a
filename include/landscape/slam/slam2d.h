#pragma once
/// \file slam2d.h  2D SLAM on the static points: scan-to-submap matching seeded by odometry,
/// keyframes, loop closures verified by registration, an SE(2) pose graph in Ceres.

#include <memory>
#include <vector>

#include "landscape/classifier/scan_classifier.h"
#include "landscape/core/point_index.h"
#include "landscape/core/trajectory.h"
#include "landscape/registration/correlative_matcher.h"
#include "landscape/registration/registration.h"
#include "landscape/slam/pose_graph.h"

namespace landscape {

class Spool;

/// \brief SLAM's front end: keyframes, the submap and each scan's match onto it.
struct FrontEndParams {
  double keyframe_distance = 0.3;  ///< m travelled before a new keyframe
  double keyframe_angle = 0.2;     ///< rad turned before a new keyframe
  int submap_keyframes = 15;       ///< keyframes in the local submap
  double submap_voxel = 0.05;      ///< m
  RegistrationParams registration = [] {
    RegistrationParams s;
    s.method = RegistrationMethod::Plane;
    s.planar = true;
    s.max_distance = 0.5;
    s.neighbours = 8;
    s.max_iterations = 30;
    s.huber = 0.1;
    return s;
  }();
  double min_inlier_ratio = 0.5;  ///< a scan match needs this share of points matched
  /// m: the standard deviation given to each point's point-to-line residual when a scan match is
  /// weighed against a pose prior, here the odometry's prediction with the odometry noise model
  /// (BackEndParams), as Cartographer's scan matcher weighs its translation and rotation terms.
  /// Along a corridor, where the points leave the pose free, the odometry holds it. Freiburg
  /// relations (m): aces 0.0369 -> 0.0361, intel 0.0163 -> 0.0160, fr079 0.0436 either way; 0.1
  /// broke fr079 (0.112), so the prior stays weak. 0: no prior.
  double point_sigma = 0.03;
  /// Front end: a correlative search (Olson 2009) around the odometry prediction seeds the scan's
  /// ICP against the submap, so that ICP starts in the right basin (a wrong local minimum was the
  /// front end's largest error on intel). Off: ICP starts at the prediction.
  bool correlative = false;
  double linear_window = 0.2;   ///< m, +- around the prediction
  double angular_window = 0.1;  ///< rad, +- around the prediction
  double resolution = 0.03;     ///< m, likelihood field cell (and translation step)
  double max_range = 15.0;      ///< m, scan points the search uses
};

/// \brief The motion check: when a scan match may overrule the odometry.
struct MotionCheckParams {
  /// Motion check: a match may disagree with the odometry of its step by sigmas
  /// standard deviations of the odometry model below, and at least by the floors; beyond, the
  /// odometry is used instead.
  double sigmas = 3.0;
  double translation = 0.25;  ///< m, floor
  double rotation = 0.15;     ///< rad, floor
  /// The check compares the match with the odometry over this many scans back, from the pose
  /// estimated there: a log's odometry can be right over a second yet wrong by a step (aces,
  /// scan 1840: the odometry said -7.2 deg, the match -16.0, the truth over scans 1836-1842
  /// -49.9 deg; the one-step check kept the odometry and drew the corner 9 deg short).
  int span = 5;
  /// ... and at most this path (m): the span is for jitter that cancels within a second, not for
  /// the drift of a longer path (sparse logs, 1 m a scan: over five scans orebro 0.21 -> 0.64 m).
  double span_path = 0.5;
  /// A match the check doubts is kept when it explains clearly more of the scan than the odometry
  /// does: this much larger a share of its points within distance of the submap
  /// (in a corridor, where a match can slide, both explain about as much and odometry wins).
  double margin = 0.2;
  double distance = 0.05;  ///< m
  /// A match that places less than this share of the scan's points within distance of the submap
  /// has too little support to trust even where the odometry agrees: it is doubted like one the
  /// check fails, so kept only when it explains the scan clearly better (margin) than the
  /// prediction. Sparse logs entering new ground (orebro, 2 m steps, scan 213: 16 % at the match,
  /// a 9 deg error that the 3-sigma bound let through; the odometry was 0.25 deg off). 0: off.
  double min_share = 0.2;
};

/// \brief Loop closures: candidates, their correlative search and registration, their checks.
struct LoopClosureParams {
  /// m, plus drift of the path since the candidate. 4 m reaches loop5's ends (the robot stops
  /// 4.6 m short of its start); 2.5 m did not, and 4 m leaves the simulated scenes within 1 mm.
  double search_radius = 4.0;
  int min_separation = 40;     ///< keyframes between a loop's two ends
  double max_fitness = 0.003;  ///< m^2 mean squared point-to-line residual
                               ///< (RegistrationResult::residual_fitness) an accepted closure may have, ...
  double fitness_factor =
      2.0;  ///< ... or this times the median of the scan matches so far (the sensor's scale)
  double min_inlier_ratio = 0.75;
  /// A closure must also hold on every return of the keyframe, the filter's removals included: at
  /// least this share of them (within max_range) lands within overlap_distance of the
  /// map around the candidate. fr079 (full rate): the closures of --no-filter reach 0.55-1.0; a
  /// wrong one in a crowd that 92 kept points of 326 supported, 0.39.
  double min_overlap = 0.5;
  double overlap_distance = 0.1;  ///< m
  double max_correction = 0.3;  ///< m: the loop search window is +- this, plus drift of the path between ...
  /// ... but at most this, plus drift of the path since the last accepted closure, ...
  double max_window = 4.0;
  /// ... and never more than this. Sparse logs whose first loop comes after a long path drift past
  /// 4 m before it (freiburg-campus, 700 m: 4.2 m; missed at 4 m on one seed of three, ATE 4.5 m
  /// against 0.3 m); logs that close loops every few metres keep the 4 m cap and its cost.
  double max_open_window = 8.0;
  double angular_window = 0.2;  ///< rad: the search covers +- this, plus angular_drift per m of path ...
  double angular_drift = 0.005;
  double max_angular_window = 0.8;  ///< ... but at most this
  double sigma = 0.03;              ///< m, a closure's uncertainty along its best-constrained direction
  double resolution = 0.1;          ///< m, cell of the correlative search's likelihood field
  double max_range = 15.0;          ///< m, scan points the correlative search uses
  double min_score = 0.5;           ///< mean likelihood (correlative matching) a closure needs
  double max_refinement = 0.15;     ///< m (and 2x in rad) ICP may move a closure from the correlative answer
  double drift = 0.03;              ///< share of the path between a loop's ends it may have drifted
  int candidates = 3;               ///< closures tried per keyframe (the nearest, spread along the path)
  int candidate_spacing = 10;       ///< keyframes between two candidates of one keyframe
  double max_chi2 = 16.0;           ///< a closure whose error after optimisation exceeds this is dropped
  /// m: ... or whose translation residual does: a closure slid along a corridor is cheap in chi2
  /// (its information is weak along the axis) yet the graph cannot follow it (fr079: four closures
  /// of 2975-2984 to 4806-4815 kept 1.1-1.45 m off after optimisation, beside closures of the same
  /// keyframes to scans 189-198 that agree within 2 cm).
  double max_residual = 0.2;
  /// Closures that the graph already agrees with are added without optimising it, until the sum
  /// of their chi2 (at the poses of the last optimisation) passes this; then the graph is
  /// optimised and every closure added since the last optimisation checked (max_chi2). A closure
  /// that would move its keyframe more than max_correction is not added to a graph with waiting
  /// closures: the graph is optimised first and the closure searched again. Revisits of a closed area add
  /// many closures, and optimising the whole graph for each makes the cost quadratic in the log
  /// (robotdata2 x10: 236.7 s against 8.6 s at 1x; 134.7 s at 16). A bound on each closure alone
  /// (the rule before) let small pulls pile up unoptimised until a sparse log's last scans
  /// drifted (csail, seed 1: ATE 0.111 -> 0.158 m; the sum: 0.125). Without the max_correction
  /// rule, aces at full rate without the filter kept closures that slide 2.4-2.6 m along a
  /// corridor, whose weak information there makes their chi2 cheap (relations 0.041 -> 0.061 m,
  /// maximum 0.93 -> 1.94 m): they were searched from poses the waiting closures had not yet
  /// corrected, so such a closure is searched again after an optimisation (aces: 0.0395 m, maximum
  /// 0.31 m). Still off (0: every closure optimised at once) by default: at 16, infinite-corridor
  /// with medium drift and the filter fails on two seeds of three (ATE 1.85 and 1.76 m against
  /// 0.53 and 0.39 at 0), the other nine CARMEN logs within the filter bar.
  double optimise_chi2 = 0.0;
};

/// \brief The pose graph's odometry model and edges.
struct BackEndParams {
  /// Odometry noise model (a random walk, as the simulator's): over a motion of distance d and
  /// turn a, sigma_t = odometry_translation * sqrt(d), sigma_r = odometry_rotation * sqrt(d + |a|).
  /// It sets the motion check and the odometry constraint between keyframes.
  /// Odometry between keyframes as a pose-graph edge besides the scan match. Off by default: it
  /// lowers ATE on intel (0.076 -> 0.064 m) but carries a biased odometry's heading drift into
  /// the graph (the long loop scene: 0.012 -> 0.077 m). See docs/results.md.
  bool odometry_constraint = false;
  double odometry_translation = 0.05;  ///< m per sqrt(m)
  double odometry_rotation = 0.05;     ///< rad per sqrt(m + rad)
  /// finish(): every scan is registered again onto the keyframes within this many of its own, at
  /// their optimised poses (the keyframes after it too, which the front end had not seen), with
  /// its pose as a prior of refine_translation / refine_rotation against points of
  /// FrontEndParams::point_sigma. Freiburg relations with the other changes of that commit: intel
  /// 0.0158 -> 0.0144 m, aces 0.0361 -> 0.0352, fr079 0.0434 -> 0.0425. 0: off.
  int refine_keyframes = 5;
  double refine_translation = 0.015;  ///< m
  double refine_rotation = 0.0075;    ///< rad
  /// A refinement that moves a scan farther than this (m, and rad) is not taken.
  double refine_max_move = 0.1;
};

struct SlamParams {
  bool filter = true;  ///< false: every point static (the baseline)
  FrontEndParams front_end;
  MotionCheckParams motion_check;
  LoopClosureParams loop;
  BackEndParams back_end;
};

/// \brief One accepted loop closure: the scans at its two ends and how far it moved the later
/// keyframe from where the graph had it when the closure was found.
struct LoopClosureRecord {
  std::size_t from_scan = 0, to_scan = 0;
  double shift = 0.0, turn = 0.0;  ///< m, rad
  bool kept = true;                ///< false: dropped as inconsistent after optimisation
};

struct SlamSummary {
  std::size_t scans = 0, keyframes = 0, matches_rejected = 0;
  /// Scan matches the odometry disagreed with; those it agreed with but the submap supported too
  /// little (MotionCheckParams::min_share); and those of both kept because they explained the
  /// scan clearly better than the prediction (MotionCheckParams::margin).
  std::size_t motion_checks_failed = 0, matches_unsupported = 0, motion_checks_overruled = 0;
  std::size_t loops_accepted = 0, loops_rejected = 0, loops_inconsistent = 0;
  std::size_t optimisations = 0;  ///< of the whole graph while closing loops (finish() adds one)
  double classify_ms = 0, match_ms = 0, loop_ms = 0, optimise_ms = 0, refine_ms = 0;
  std::vector<LoopClosureRecord> closures;  ///< every closure that passed registration, in order
};

/// \brief Feed classified scans in order; finish() closes loops, optimises and returns the
/// trajectory (one pose per scan, robot base, first at the origin with yaw 0).
class Slam2D {
 public:
  explicit Slam2D(const SlamParams& params);
  ~Slam2D();
  Slam2D(const Slam2D&) = delete;
  Slam2D& operator=(const Slam2D&) = delete;
  void add(const ClassifiedScan& scan);
  Trajectory finish();
  const SlamSummary& summary() const { return summary_; }

 private:
  struct Keyframe {
    int node;                             // pose graph node
    std::vector<Eigen::Vector3f> points;  // static points in the keyframe's sensor frame
    Pose2D mount;                         // sensor in the robot frame
    double path;                          // m travelled when taken
    Pose2D odometry;                      // the robot's odometry pose when taken
    std::size_t scan;                     // index of the scan it was taken at
    std::vector<Eigen::Vector3f> all;     // every return (the dynamic ones too) when the filter removed some
  };
  struct ScanRef {
    double t;
    int keyframe;    // index into keyframes_
    Pose2D offset;   // robot pose relative to that keyframe's robot pose
    bool refinable;  // enough static points to register (their x, y in the points spool)
    Pose2D mount;
  };
  /// The static points of the last submap_keyframes keyframes, in the map frame, downsampled;
  /// rebuilt (with its likelihood field) when a keyframe was added or the graph moved.
  const std::vector<Eigen::Vector3f>& submap();
  /// The scan-to-submap match of one scan's points from the odometry prediction.
  RegistrationResult matchScan(const std::vector<Eigen::Vector3f>& points, const Pose2D& predicted_sensor,
                               const Pose2D& step);
  /// The static points of keyframes first..last at their optimised poses, downsampled.
  std::vector<Eigen::Vector3f> keyframeMap(std::size_t first, std::size_t last) const;
  /// A scan's pose registered again onto `map` from `pose` (BackEndParams::refine_keyframes).
  Pose2D refine(const ScanRef& scan, const std::vector<Eigen::Vector3f>& points, const Pose2D& pose,
                const std::vector<Eigen::Vector3f>& map) const;
  /// Whether the scan is refined (refine_keyframes, enough points); if so its static points go to
  /// disk (x, y floats) until finish(), so that memory does not grow with every scan of the log
  /// (robotdata2 x10: 128 MB with them in memory, 98 MB now).
  bool spoolPoints(const std::vector<Eigen::Vector3f>& points);
  /// The next refinable scan's points from the spool, in order.
  std::vector<Eigen::Vector3f> spooledPoints();
  /// Past keyframes close enough to keyframe k to be a loop's other end, nearest first.
  std::vector<std::size_t> loopCandidates(std::size_t k) const;
  enum class LoopTry { Rejected, Added, Stale };
  /// Registers keyframe k against the map around keyframe j; adds the closure when it passes.
  /// Stale (nothing added): `graph_stale` (closures wait unoptimised) and the closure would move
  /// the keyframe more than max_correction.
  LoopTry tryLoop(std::size_t k, std::size_t j, bool graph_stale);
  /// Closes loops at keyframe k; optimises and checks them, or lets them wait (optimise_chi2).
  void closeLoops(std::size_t k);
  /// Optimises the graph, then drops the closures since the last optimisation that the other
  /// constraints disagree with (max_chi2) and optimises again without them.
  void optimiseAndCheck(std::size_t k);
  /// Path (m) over which keyframe k may have drifted from keyframe j: since j, or since the last
  /// accepted closure if that is more recent.
  double driftPath(std::size_t k, std::size_t j) const;
  /// The cap on keyframe k's loop search window: max_window, plus drift of the path since the
  /// last accepted closure, at most max_open_window.
  double maxLoopWindow(std::size_t k) const;
  double maxLoopFitness();
  /// loop_min_overlap's share of `points` (sensor frame) moved by T onto `map`.
  double overlap(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& map,
                 const Eigen::Isometry3d& T) const;
  struct OdometrySigma {
    double translation, rotation;
  };
  OdometrySigma odometrySigma(const Pose2D& motion) const;
  /// Whether a match placing the robot at `robot` agrees with the odometry (see motion_check_span).
  bool agreesWithOdometry(const Pose2D& robot, const Pose2D& odometry) const;
  /// The submap behind a KD-tree (built on first use after the submap changed).
  const IndexedScan& submapIndex();
  /// Share of the scan's points (sensor frame) that lie within motion_check.distance of the submap
  /// when moved by T.
  double submapShare(const std::vector<Eigen::Vector3f>& points, const Eigen::Isometry3d& T);
  /// Whether at least min_share of the scan's points lie within distance of the submap at `match`.
  bool supported(const std::vector<Eigen::Vector3f>& points, const Eigen::Isometry3d& match);
  /// Whether the scan fits the submap clearly better at the match than at the odometry's prediction.
  bool explainsBetter(const std::vector<Eigen::Vector3f>& points, const Eigen::Isometry3d& match,
                      const Pose2D& predicted_sensor);
  PoseEdge odometryEdge(int from, int to, const Pose2D& motion) const;

  SlamParams params_;
  SlamSummary summary_;
  PoseGraph2D graph_;
  std::vector<Keyframe> keyframes_;
  std::vector<ScanRef> scans_;
  std::unique_ptr<Spool> points_;  // refine_keyframes: each refinable scan's static points
  std::vector<Eigen::Vector3f> submap_;
  std::unique_ptr<CorrelativeMatcher> submap_field_;
  std::unique_ptr<IndexedScan> submap_index_;  // built when the motion check needs it
  bool submap_stale_ = true;
  Pose2D last_odometry_, estimate_, last_keyframe_estimate_;
  double path_ = 0.0;
  /// the closures added since the graph was last optimised: (edge, index in summary_.closures)
  std::vector<std::pair<std::size_t, std::size_t>> unchecked_;
  double closed_path_ = 0.0;           // path_ at the keyframe of the last accepted loop closure
  std::vector<double> match_fitness_;  // of the accepted scan matches
  struct Recent {
    Pose2D odometry, estimate;
    double path;  // path_ then
  };
  std::vector<Recent> recent_;  // the last motion_check_span scans, oldest first
  bool started_ = false;
};

}  // namespace landscape
