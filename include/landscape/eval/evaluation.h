#pragma once
/// \file evaluation.h  Metrics against ground truth: per-beam labels, trajectories, maps.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "landscape/core/labels.h"
#include "landscape/core/trajectory.h"
#include "landscape/io/log_reader.h"
#include "landscape/map/occupancy_grid.h"

namespace landscape {

// ---- labels --------------------------------------------------------------------------------
/// \brief Dynamic-class confusion counts and the METHOD.md section 6 metrics.
/// Beams that are invalid in the ground truth are excluded; a predicted `invalid` on a valid
/// ground-truth beam counts as "not dynamic".
struct LabelMetrics {
  std::size_t true_positive = 0, false_positive = 0, false_negative = 0, true_negative = 0;
  std::size_t excluded = 0;  ///< ground-truth invalid beams
  double precision = 0, recall = 0, f1 = 0;
  double iou = 0;              ///< TP / (TP + FP + FN); 1 when there is nothing dynamic at all
  double static_accuracy = 0;  ///< TN / (TN + FP)
  double predicted_dynamic_rate = 0, true_dynamic_rate = 0;  ///< over evaluated beams
};

/// Fills the rates from the counts (empty denominators give 1: nothing to find, nothing wrong).
void finishLabelMetrics(LabelMetrics& m);

/// \brief Compares two label sets matched on (scan, beam).
/// \throws InputError naming the file and line of a row missing from, or extra to, the other.
LabelMetrics evaluateLabels(const std::vector<LabelRow>& predicted, const std::vector<LabelRow>& truth,
                            const std::string& predicted_path, const std::string& truth_path);

// ---- trajectories ----------------------------------------------------------------------------
/// \brief Least-squares rigid SE(2) transform T minimising sum_i |T a_i - b_i|^2 (Kabsch in 2D).
Pose2D alignSE2(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b);

struct RelativeError {
  double delta = 0;  ///< path length between the pose pairs (m)
  std::size_t pairs = 0;
  double translation_rmse = 0, rotation_rmse_deg = 0;
};

struct TrajectoryMetrics {
  std::size_t matched = 0, unmatched = 0;
  Pose2D alignment;  ///< applied to the prediction (identity with --no-align)
  double ate_rmse = 0, ate_mean = 0, ate_max = 0;
  std::vector<RelativeError> rpe;  ///< one per requested delta
};

/// \brief ATE (after alignment unless `align` is false) and RPE over the given path lengths.
/// Poses are matched by timestamp within `max_time_difference`. \throws std::invalid_argument
/// when no pose matches.
TrajectoryMetrics evaluateTrajectory(const Trajectory& predicted, const Trajectory& truth, bool align,
                                     const std::vector<double>& rpe_deltas = {1.0, 5.0},
                                     double max_time_difference = 0.02);

// ---- the Freiburg SLAM benchmark's relations (Kuemmerle et al. 2009) --------------------------
/// \brief One relation: the robot pose at t2 in the frame of the pose at t1, x(t1)^-1 (+) x(t2).
struct Relation {
  double t1 = 0, t2 = 0;
  Pose2D motion;
  std::size_t line = 0;  ///< line of the relations file
};

/// \brief Reads a relations file: `t1 t2 x y z roll pitch yaw` a line (z, roll, pitch must be 0);
/// `#` starts a comment. \throws InputError naming the file and line.
std::vector<Relation> readRelations(const std::string& path);

/// Relation stamps match trajectory stamps within this (s): the relations carry the laser lines'
/// ipc_timestamp to the microsecond.
constexpr double kRelationTimeTolerance = 1e-4;

/// \brief Mean, standard deviation and maximum of one error measure over the matched relations.
struct ErrorStatistics {
  double mean = 0, std = 0, max = 0;
};

/// \brief The Kuemmerle et al. 2009 metric: for every relation the estimate d = x(t1)^-1 (+) x(t2)
/// and the error e = d*^-1 (+) d; absolute (|translation(e)| in m, |yaw(e)| in deg) and squared
/// (their squares) errors, each as mean, standard deviation (population) and maximum.
struct RelationMetrics {
  std::size_t matched = 0, unmatched = 0;
  std::vector<std::size_t> unmatched_lines;   ///< relations-file lines of the unmatched relations
  ErrorStatistics translation, rotation_deg;  ///< absolute
  ErrorStatistics translation_squared, rotation_squared_deg;  ///< squared (m^2, deg^2)
};

/// \brief Scores a trajectory on relations: both stamps of a relation must match a pose within
/// `max_time_difference` (the nearest one; stamps need not be sorted); relations that do not are
/// counted in `unmatched`, never silently dropped. \throws std::invalid_argument when none match.
RelationMetrics evaluateRelations(const Trajectory& trajectory, const std::vector<Relation>& relations,
                                  double max_time_difference = kRelationTimeTolerance);

// ---- trajectory consistency without ground truth: revisits ---------------------------------
/// \brief Which scan pairs count as revisits, and how a pair's fit is scored.
struct RevisitFitParams {
  double distance = 0.7;            ///< m: the two sensor poses at most this far apart ...
  double yaw = 0.5;                 ///< rad: ... and at most this much turned, in every trajectory
  std::size_t min_separation = 60;  ///< scans between the two (a revisit, not the next scan)
  std::size_t max_pairs = 200;      ///< evenly strided subset of the qualifying pairs
  double max_gap = 0.3;             ///< m: two neighbours farther apart are not one surface
  double cap = 0.3;                 ///< m: a point's distance is truncated here (no overlap)
  double kept_fraction = 0.7;       ///< the pair's score: mean of this smallest share
};

/// \brief The fit of revisit pairs under several trajectories of the same log, on the same pairs.
struct RevisitFit {
  std::size_t pairs = 0;         ///< pairs scored (revisits in every trajectory)
  std::vector<double> residual;  ///< per trajectory: mean of the pairs' scores (m)
  std::vector<std::size_t>
      best;  ///< per trajectory: pairs where its score is the lowest (ties: the earlier trajectory)
};

/// \brief How well each trajectory lays a scan onto the scans it revisits, without ground truth.
/// `scans[n]` are scan n's returns in its sensor frame; `sensor_poses[k][n]` is trajectory k's
/// pose of that sensor. A pair (i, j), j >= i + min_separation, qualifies when the two poses are
/// within `distance` and `yaw` in every trajectory. Its score under a trajectory places scan j
/// into scan i's frame by T_i^-1 T_j and takes each point's point-to-line distance
/// |(p - a) x (b - a)| / |b - a| to the line through its two nearest points a, b of scan i
/// (|p - a| when they are more than `max_gap` apart), truncated at `cap`; the score is the mean
/// of the smallest `kept_fraction` of these. A trajectory that fits the scans better scores lower.
/// \throws std::invalid_argument when the trajectories and scans differ in length.
RevisitFit evaluateRevisitFit(const std::vector<std::vector<Eigen::Vector2f>>& scans,
                              const std::vector<std::vector<Pose2D>>& sensor_poses,
                              const RevisitFitParams& settings = {});

/// \brief evaluateRevisitFit of trajectories (TUM files, one robot pose per scan of the log) on a
/// laser log, streamed: every scan's returns in its sensor frame, each trajectory's sensor pose
/// per scan (the trajectories give the robot base, the log the sensor's mounting on it).
/// \throws InputError naming the file when a trajectory has no pose for a scan, or too many.
RevisitFit evaluateRevisitFitOnLog(const std::string& log, Format format, const BagTopics& topics,
                                   const std::vector<std::string>& trajectories,
                                   const RevisitFitParams& params = {});

// ---- maps ------------------------------------------------------------------------------------
/// Default tolerance for a predicted wall to count as on a reference wall.
constexpr double kMapTolerance = 0.15;  // m

struct MapMetrics {
  std::size_t predicted_occupied = 0, reference_occupied = 0;
  std::size_t matched_predicted = 0;  ///< predicted occupied within tolerance of a reference wall
  std::size_t observed_reference = 0, matched_reference = 0;  ///< reference walls the prediction saw / hit
  std::size_t ghosts = 0;  ///< predicted occupied where the reference is confidently free
  double precision = 0, recall = 0, ghost_fraction = 0;
  Pose2D alignment;            ///< predicted frame -> reference frame
  double alignment_score = 0;  ///< mean truncated distance of predicted walls to reference walls (m)
};

/// \brief Occupied precision and recall within `tolerance`, and the ghost fraction (predicted
/// occupied cells where the reference is confidently free and no reference wall is within
/// tolerance). With `search_alignment`, first searches the rigid transform that best lays the
/// predicted walls onto the reference walls (coarse grid over yaw and shift, then local refinement).
MapMetrics evaluateMap(const OccupancyGrid& predicted, const OccupancyGrid& reference, double tolerance,
                       bool search_alignment);

// ---- dynamic-point removal in 3D maps (the DynamicMap benchmark) -----------------------------
/// A ground-truth point counts as kept when an output point lies within this distance of it
/// (the DynamicMap benchmark's rule for its 0.1 m voxel maps).
constexpr double kDynamicMapDistance = 0.05;  // m

/// \brief Scores of the DynamicMap benchmark (Zhang, Duberg, Jensfelt 2023, "A Dynamic Points
/// Removal Benchmark in Point Cloud Maps"), in percent.
struct DynamicMapMetrics {
  std::size_t output_points = 0;
  std::size_t static_points = 0, dynamic_points = 0;  ///< in the ground truth
  std::size_t kept_static = 0, removed_dynamic = 0;
  double sa = 0;  ///< static accuracy: kept static / static
  double da = 0;  ///< dynamic accuracy: removed dynamic / dynamic
  double aa = 0;  ///< associated accuracy: sqrt(SA * DA)
  double ha = 0;  ///< harmonic mean of SA and DA: 2 SA DA / (SA + DA)
};

/// \brief SA, DA, AA and HA of a cleaned map `output` against the ground-truth map `truth`
/// whose points `truth_dynamic` marks: a ground-truth point is kept when its nearest output point
/// is within `distance`, removed otherwise. A ground truth without dynamic (static) points
/// leaves DA (SA), and with them AA and HA, undefined: NaN.
DynamicMapMetrics evaluateDynamicMap(const std::vector<Eigen::Vector3f>& output,
                                     const std::vector<Eigen::Vector3f>& truth,
                                     const std::vector<bool>& truth_dynamic,
                                     double distance = kDynamicMapDistance);

/// \brief evaluateDynamicMap of a cleaned map file (PCD, PLY: its points) against a ground-truth
/// map file whose intensity marks the dynamic points (1; the benchmark's gt_cloud.pcd).
/// \throws InputError naming the file: no intensity field, no points, a label that is no number.
DynamicMapMetrics evaluateDynamicMapFiles(const std::string& output, const std::string& truth,
                                          double distance = kDynamicMapDistance);

}  // namespace landscape
