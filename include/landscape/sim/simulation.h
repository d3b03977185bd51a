#pragma once
/// \file simulation.h  2D worlds with walking people, seen by a CMU-like laser: ground truth.
///
/// A scene is a floor plan (procedural office, hall, loop corridor, or the real Wean Hall map),
/// a robot driving a collision-free path, people walking their own paths on two legs, and an
/// odometry that drifts. Every beam is ray cast against walls and legs, so the simulator knows
/// what each beam hit: the ground-truth labels the real logs lack.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "landscape/core/labels.h"
#include "landscape/core/pose.h"
#include "landscape/map/occupancy_grid.h"

namespace landscape::sim {

enum class WorldKind { Office, Hall, Loop, Wean };
std::string worldName(WorldKind kind);
/// \throws std::invalid_argument for an unknown name.
WorldKind parseWorld(const std::string& name);

/// \brief Odometry drift: per-step noise whose variance grows with the motion, plus a bias.
/// For a step of translation d (m) and rotation |dtheta| (rad):
///   sigma_translation = translation * sqrt(d),
///   sigma_rotation    = rotation_per_metre * sqrt(d) + rotation_per_radian * sqrt(|dtheta|),
/// and the heading gains `heading_bias` * d each step (a slow, one-sided drift).
/// So after L metres of straight driving the heading error has a spread of
/// rotation_per_metre * sqrt(L) and a bias of heading_bias * L.
struct OdometryNoise {
  double translation = 0.0;          ///< m per sqrt(m)
  double rotation_per_metre = 0.0;   ///< rad per sqrt(m)
  double rotation_per_radian = 0.0;  ///< rad per sqrt(rad)
  double heading_bias = 0.0;         ///< rad per m
};
/// One odometry increment corrupted by `noise` (the equations above): the true `delta` (robot
/// motion between two records, in the earlier pose's frame) with noise drawn from `rng`.
Pose2D perturbIncrement(const Pose2D& delta, const OdometryNoise& noise, std::mt19937_64& rng);

/// \brief Rewrites a laser log (CMU, CARMEN, DP-SLAM) with drift added to its odometry: every
/// pose field is replaced, consecutive poses differing by the true increment perturbed with
/// perturbIncrement; everything else is copied. For CARMEN "corrected" logs, whose poses are a
/// reference trajectory, this makes a SLAM benchmark with a reference. Written atomically.
/// \throws InputError for bad input, OutputError when the output cannot be written.
void addOdometryNoise(const std::string& input, const std::string& output, const OdometryNoise& noise,
                      std::uint64_t seed);

/// Levels: "none", "good" (good wheel odometry), "medium", "bad".
OdometryNoise odometryNoiseLevel(const std::string& level);
std::vector<std::string> odometryNoiseLevels();

/// \brief Everything that defines a scene. Defaults are the CMU scanner and robot.
struct SceneParams {
  std::string name = "custom";
  WorldKind world = WorldKind::Office;
  std::string wean_map;  ///< path of wean.dat(.gz), for WorldKind::Wean
  std::size_t scans = 300;
  std::uint64_t seed = 1;
  // people
  int people = 4;                     ///< walkers on their own routes
  int escorts = 0;                    ///< people walking with the robot, around it (crowds)
  double person_speed_min = 0.8;      ///< m/s
  double person_speed_max = 1.4;      ///< m/s
  double crossing_fraction = 0.5;     ///< share of walkers whose route crosses close in front of the robot
  double stop_and_go_fraction = 0.0;  ///< share of walkers that stand still for a while, then walk
  // robot and sensor (CMU: 180 beams over 180 degrees, 5 Hz scans, 10 Hz odometry)
  double robot_speed = 0.45;  ///< m/s (0.3-0.6)
  std::string odometry_noise = "good";
  double range_noise = 0.01;    ///< m, one sigma, before the 1 cm quantisation of the log
  double max_range = 30.0;      ///< m; farther beams are no-returns (8183 cm)
  double dropout = 0.002;       ///< probability that a beam has no return anyway
  double scan_rate = 5.0;       ///< Hz
  double odometry_rate = 10.0;  ///< Hz
};

/// The named scenes: sample, sparse, crowd, dominant-crowd, slow, static, stop-and-go, loop, wean.
std::vector<std::string> sceneNames();
/// \throws std::invalid_argument for an unknown name.
SceneParams namedScene(const std::string& name);

/// Label rule: a beam is dynamic when its first hit is a leg of a person faster than this.
constexpr double kDynamicSpeed = 0.05;  // m/s
constexpr double kLegRadius = 0.06;     // m
constexpr double kLaserOffset = 0.25;   // m ahead of the robot centre, as the CMU robot

/// \brief One odometry record (10 Hz).
struct OdometryRecord {
  double t = 0.0;
  Pose2D odometry;  ///< robot base in the odometry frame
};

/// \brief One simulated scan with its truth.
struct SimScan {
  std::size_t index = 0;
  double t = 0.0;
  Pose2D truth;                     ///< robot base in the map frame (first pose at the origin, yaw 0)
  Pose2D odometry;                  ///< robot base in the odometry frame
  std::vector<double> ranges;       ///< metres as measured (noise, 1 cm steps); no return: max_range_reading
  std::vector<Label> labels;        ///< static / dynamic / invalid per beam
  std::vector<int> hit_person;      ///< person index each beam's first hit belongs to, -1 for walls or none
  std::vector<double> true_ranges;  ///< noise-free distance to the first hit (infinity for none)
  std::vector<Eigen::Vector2d> legs;  ///< centres of every present leg (map frame)
  std::vector<int> leg_person;        ///< person of each leg
};

/// The range written for a no-return: 8183 cm.
constexpr double kNoReturnReading = 81.83;

/// \brief A simulated scene: world, robot route, people. Deterministic for a seed.
class Simulator {
 public:
  /// \throws std::invalid_argument for an inconsistent config, InputError for a bad Wean map.
  explicit Simulator(const SceneParams& config);
  ~Simulator();

  const SceneParams& config() const;
  /// The true static map in the map frame (first robot pose at the origin, yaw 0).
  const OccupancyGrid& map() const;
  /// Beam angle of beam i in the laser frame (CMU: -90 deg + i deg).
  double beamAngle(std::size_t i) const;
  std::size_t beams() const { return 180; }

  /// Runs the scene, calling `on_odometry` for every odometry record and `on_scan` for every
  /// scan, in time order (odometry first at equal times).
  void run(const std::function<void(const OdometryRecord&)>& on_odometry,
           const std::function<void(const SimScan&)>& on_scan);

  /// Each person's track in the map frame, sampled at the scan times while present (for pictures).
  const std::vector<std::vector<Eigen::Vector2d>>& personTracks() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace landscape::sim
