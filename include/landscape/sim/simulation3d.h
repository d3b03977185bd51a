#pragma once
/// \file simulation3d.h  A spinning 3D LiDAR in a street or a hall with moving people and cars:
/// ground-truth labels per point, written in the DynamicMap layout (pcd/NNNNNN.pcd: world-frame
/// points, the sensor pose in VIEWPOINT; gt_cloud.pcd) and as KITTI velodyne .bin + SemanticKITTI .label.

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "landscape/io/cloud_io.h"
#include "landscape/io/lidar.h"

namespace landscape::sim3d {

/// \brief The scanner: `rings` beams spread evenly over [elevation_min, elevation_max], each
/// sampled at `columns` azimuths over 360 degrees per revolution (one revolution = one frame).
struct LidarParams {
  int rings = static_cast<int>(kDefaultLidarBeams.rings);
  int columns = static_cast<int>(kDefaultLidarBeams.columns);
  double elevation_min = kDefaultLidarBeams.elevation_min;  ///< rad
  double elevation_max = kDefaultLidarBeams.elevation_max;  ///< rad
  double max_range = 80.0;                                  ///< m, farther: no return
  double min_range = 0.5;                                   ///< m, nearer: no return (the vehicle itself)
  double range_noise = 0.01;                                ///< m, one sigma
  double mount_height = 1.8;                                ///< m above the ground
};

/// \brief A named scene and its overrides.
struct SceneParams {
  std::string scene = "street";  ///< street or hall
  int frames = 100;
  double rate = 10.0;          ///< frames per second
  double vehicle_speed = 2.0;  ///< m/s of the sensor platform
  int people = 12;
  int cars = 4;               ///< moving cars (the street also has parked ones)
  double stop_and_go = 0.25;  ///< share of movers that stand still for a while, then move
  std::uint64_t seed = 7;
  /// Odometry drift: the frames carry (VIEWPOINT) odometry that turns this many rad per metre
  /// travelled more than the platform did and overstates every step by `drift_scale`;
  /// poses.txt and gt_cloud.pcd keep the true poses. 0, 0: the frames carry the true poses.
  double drift_yaw = 0.0;    ///< rad / m
  double drift_scale = 0.0;  ///< fraction of each step
  LidarParams lidar;
};

/// Scenes `simulate lidar --scene` knows.
const std::vector<std::string>& sceneNames();
/// The named scene's settings. \throws std::invalid_argument for an unknown name.
SceneParams namedScene(const std::string& name);

/// SemanticKITTI classes the simulator writes (moving ones are 252-259).
enum class Semantic : std::uint32_t {
  Road = 40,
  Building = 50,
  Pole = 80,
  Car = 10,
  Person = 30,
  MovingCar = 252,
  MovingPerson = 254
};

/// \brief One frame: the points in the sensor frame (the pose in sensor_origin_ /
/// sensor_orientation_, map frame) and per point its class and whether it is dynamic.
struct SimFrame {
  Cloud cloud;
  std::vector<Semantic> semantic;
  std::vector<std::uint8_t> dynamic;                           ///< 1 on a mover that is moving at this frame
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();      ///< the true sensor pose (map frame)
  Eigen::Isometry3d odometry = Eigen::Isometry3d::Identity();  ///< what the cloud carries (drifting)
};

/// \brief Simulates a scene frame by frame (the movers advance between frames).
class LidarSimulator {
 public:
  explicit LidarSimulator(const SceneParams& settings);
  ~LidarSimulator();
  /// The next frame; false after settings.frames.
  bool next(SimFrame& frame);

 private:
  struct World;
  SceneParams settings_;
  std::unique_ptr<World> world_;
  int frame_ = 0;
  Eigen::Isometry3d previous_pose_ = Eigen::Isometry3d::Identity(), odometry_ = Eigen::Isometry3d::Identity();
};

/// \brief Totals of a written sequence.
struct SequenceCounts {
  std::size_t frames = 0, points = 0, dynamic_points = 0;
  std::size_t gt_points = 0, gt_dynamic_points = 0;  ///< gt_cloud.pcd (thinned to gt_voxel)
};

/// \brief Writes a whole scene into `folder`: pcd/NNNNNN.pcd in the KTH DynamicMap benchmark's
/// convention (the points in the world frame, moved there by the odometry; VIEWPOINT: the odometry,
/// the rays' origin), gt_cloud.pcd
/// (every frame's points in the map frame at the true poses, one per gt_voxel cell, intensity 1 =
/// dynamic), poses.txt (the true poses, KITTI: 3x4 row-major per frame), trajectory.tum (the same
/// relative to the first, stamped with the frame index) and, with `kitti`, velodyne/NNNNNN.bin +
/// labels/NNNNNN.label.
/// \throws OutputError when a file cannot be written.
SequenceCounts writeSequence(const SceneParams& settings, const std::string& folder, bool kitti,
                             double gt_voxel = 0.1);

}  // namespace landscape::sim3d
