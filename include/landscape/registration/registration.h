#pragma once
/// \file registration.h  Rigid registration of two clouds (2D scans or 3D LiDAR): point-to-point
/// ICP, point-to-plane ICP (point-to-line in 2D), GICP (own code, nanoflann) and NDT (PCL's).
/// Composed as in small_gicp: one settings struct with defaulted fields, one result struct.

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

namespace landscape {

enum class RegistrationMethod { Icp, Plane, Gicp, Ndt };
std::string registrationMethodName(RegistrationMethod m);
/// icp, plane, gicp, ndt (the CLI's choices).
std::vector<std::string> registrationMethodNames();
/// "icp", "plane", "gicp", "ndt". \throws std::invalid_argument.
RegistrationMethod parseRegistrationMethod(const std::string& name);

/// \brief How to register. Transforms are named by frame: T_target_source maps source points
/// into the target frame.
struct RegistrationParams {
  RegistrationMethod method = RegistrationMethod::Gicp;
  double voxel = 0.0;         ///< m; VoxelGrid downsampling of both clouds (0: none)
  double max_distance = 1.0;  ///< m; correspondences farther apart are rejected
  int max_iterations = 64;
  double translation_epsilon = 1e-4;  ///< m; converged when an update moves less ...
  double rotation_epsilon = 1e-4;     ///< rad; ... and turns less than this
  double huber = 0.0;                 ///< m; Huber robust kernel width (0: least squares)
  int neighbours = 20;                ///< points for each normal / covariance
  bool planar = false;                ///< estimate x, y, yaw only (2D scans, ground robots)
  double ndt_resolution = 1.0;        ///< m; NDT cell size
};

/// Points this close to the origin of their cloud (m), or with a non-finite coordinate, are no
/// returns (scanners write them as zeros: about 5000 per koide scan) and never enter a
/// registration: they would pin it at the identity.
constexpr double kNoReturnRadius = 1e-3;

/// \brief Settings chosen from the clouds, for two 3D scans (`landscape register` with no options):
/// GICP on voxels of kVoxelPerMedianRange of the clouds' median range (clamped to
/// [kMinAutoVoxel, kMaxAutoVoxel]; KISS-ICP likewise derives its voxel from the range), a Huber
/// kernel as wide as a voxel and kAutoNeighbours points per covariance. koide: 0.13 m, car: 0.23 m.
constexpr double kVoxelPerMedianRange = 1.0 / 30.0;
constexpr double kMinAutoVoxel = 0.05, kMaxAutoVoxel = 1.0;  ///< m
constexpr int kAutoNeighbours = 10;
/// The voxel (m) for two clouds: kVoxelPerMedianRange times the median distance of their returns
/// from their origins, clamped, rounded to 1 cm.
double autoVoxel(const std::vector<Eigen::Vector3f>& source, const std::vector<Eigen::Vector3f>& target);
/// `base` with the voxel, Huber width and neighbours chosen from the clouds (see autoVoxel).
RegistrationParams autoRegistrationParams(const std::vector<Eigen::Vector3f>& source,
                                          const std::vector<Eigen::Vector3f>& target,
                                          RegistrationParams base = {});

/// The settings `landscape register` starts from: RegistrationParams' with kAutoNeighbours
/// points per normal / covariance.
RegistrationParams cloudRegistrationDefaults();
/// `base` with the voxel (none: autoVoxel of the clouds) and the Huber width (none: the voxel):
/// what `landscape register` and the Python package's register() run with.
RegistrationParams chooseRegistrationParams(RegistrationParams base, std::optional<double> voxel,
                                            std::optional<double> huber,
                                            const std::vector<Eigen::Vector3f>& source,
                                            const std::vector<Eigen::Vector3f>& target);

/// \brief What a registration found.
struct RegistrationResult {
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
  bool converged = false;
  int iterations = 0;
  double fitness = 0.0;  ///< mean squared distance (m^2) of the inlier correspondences
  /// Mean squared residual of the method's own cost at the inlier correspondences: the
  /// point-to-plane (2D: point-to-line) distance for plane, the point distance for icp (= fitness),
  /// the Mahalanobis distance for gicp (unitless), 0 for ndt. Unlike fitness it does not grow
  /// where sparse samples of a wall leave gaps: a point between two samples scores 0.
  double residual_fitness = 0.0;
  double inlier_ratio = 0.0;  ///< share of source points with a correspondence within max_distance
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();  ///< (rx ry rz tx ty tz)
  std::size_t source_points = 0, target_points = 0;                               ///< after downsampling
  std::size_t no_returns = 0;  ///< points of both clouds left out (kNoReturnRadius)
  double milliseconds = 0.0;   ///< everything: downsampling, KD-tree, normals, iterations
};

/// \brief Registers `source` onto `target` from the initial guess `init`. No-returns
/// (kNoReturnRadius) are left out of both.
RegistrationResult registerClouds(const std::vector<Eigen::Vector3f>& source,
                                  const std::vector<Eigen::Vector3f>& target,
                                  const RegistrationParams& settings,
                                  const Eigen::Isometry3d& init = Eigen::Isometry3d::Identity());

/// \brief A prior on a planar registration's answer: the source's pose in the target frame is
/// believed to be `pose` with `information` on (x, y, yaw), in the units of the registration's
/// cost (m^2 of point-to-line residual per unit of the pose's squared error).
struct PlanarPrior {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
};
/// registerClouds with a prior (planar plane-to-line only; other methods ignore it).
RegistrationResult registerClouds(const std::vector<Eigen::Vector3f>& source,
                                  const std::vector<Eigen::Vector3f>& target,
                                  const RegistrationParams& settings, const Eigen::Isometry3d& init,
                                  const PlanarPrior& prior);

/// \brief Reads a rigid transform: 16 numbers of a row-major 4x4 matrix (whitespace or commas),
/// e.g. T_target_source.txt. With `row`, only the line starting with it is read and its last 16
/// numbers taken (a CSV list such as carCloudList.csv). \throws InputError naming file and line.
Eigen::Isometry3d readTransform(const std::string& path, const std::string& row = "");

/// Voxel-grid downsampling (PCL's VoxelGrid: one centroid per occupied voxel).
std::vector<Eigen::Vector3f> voxelDownsample(const std::vector<Eigen::Vector3f>& points, double voxel);

}  // namespace landscape
