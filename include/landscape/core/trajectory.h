#pragma once
/// \file trajectory.h  Trajectories in the TUM format: `t x y z qx qy qz qw` per line.

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "landscape/core/pose.h"

namespace landscape {

/// \brief A planar pose with its time stamp (seconds).
struct StampedPose {
  double t = 0.0;
  Pose2D pose;
};
using Trajectory = std::vector<StampedPose>;

/// \brief Writes TUM lines (z = 0, rotation about z) atomically. \throws OutputError.
void writeTum(const std::string& path, const Trajectory& trajectory);

/// \brief Reads a TUM file; `#` starts a comment. Roll and pitch are dropped (planar yaw kept).
/// \throws InputError naming the file and line.
Trajectory readTum(const std::string& path);

/// \brief A 6-DoF pose with its time stamp (seconds): a 3D LiDAR's trajectory.
struct StampedPose3 {
  double t = 0.0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};
using Trajectory3 = std::vector<StampedPose3>;

/// \brief Writes TUM lines (full position and rotation) atomically. \throws OutputError.
void writeTum(const std::string& path, const Trajectory3& trajectory);

/// \brief Writes the KITTI odometry layout (a `poses.txt`: the 3x4 row-major [R | t] of each pose,
/// 12 numbers a line, no stamps; what `evo_traj kitti` reads) atomically. \throws OutputError.
void writeKittiPoses(const std::string& path, const Trajectory3& trajectory);
/// The planar poses as 6-DoF ones (z = 0, rotation about z).
Trajectory3 toTrajectory3(const Trajectory& trajectory);

/// \brief Reads a TUM file with full 6-DoF poses; `#` starts a comment.
/// \throws InputError naming the file and line.
Trajectory3 readTum3(const std::string& path);

/// ATE of 3D positions: the RMSE after the least-squares rigid alignment of `predicted` onto
/// `truth` (Umeyama, no scale), pose i against pose i. \throws std::invalid_argument when the
/// sizes differ or there are none.
double ate3d(const std::vector<Eigen::Vector3d>& predicted, const std::vector<Eigen::Vector3d>& truth);

/// Re-expresses every pose relative to the first, so the first is at the origin with yaw 0.
Trajectory relativeToFirst(const Trajectory& trajectory);

/// Scans per second assumed for a log whose scans carry no usable stamps (`--scan-rate`).
constexpr double kDefaultScanRate = 1.0;
/// A stamp equal to the one before it is moved this much later (s), within kStampTolerance.
constexpr double kTieStep = 1e-6;
/// Stamps this close (s) are the same scan's (the Freiburg relations match to 1e-4 s).
constexpr double kStampTolerance = 1e-4;

/// \brief How tumOrder stamped a trajectory.
struct TumStamping {
  std::size_t reordered = 0;  ///< poses whose stamp was earlier than the one before (sorted)
  std::size_t ties = 0;       ///< stamps moved kTieStep after an equal one
  bool invented = false;      ///< the stamps were unusable and are i / rate
};

/// \brief The trajectory as TUM readers (evo) take it: strictly increasing, real stamps. Usable
/// stamps (at least half of them distinct) are kept and the poses sorted by them (intel steps
/// back 631 times); a stamp equal to the one before moves kTieStep later. Unusable ones (orebro,
/// belgioioso, csail, freiburg-campus: all equal) become i / rate. The first pose stays at the
/// origin with yaw 0. `stamps_known` false (a format without time, DP-SLAM): i / rate too.
Trajectory tumOrder(const Trajectory& trajectory, double rate, TumStamping* how = nullptr,
                    bool stamps_known = true);

/// \brief A TUM trajectory's poses looked up per scan of a log: by the scan's stamp where a pose
/// carries it (within kStampTolerance, each pose once; tumOrder sorted them), else by the scan's
/// index (stamps the log does not carry).
class ScanPoses {
 public:
  explicit ScanPoses(const Trajectory& trajectory);
  std::size_t size() const { return poses_.size(); }
  /// The pose of scan `index` stamped `stamp`; nullptr when the trajectory has no pose for it.
  const Pose2D* find(std::size_t index, double stamp);

 private:
  std::vector<StampedPose> poses_;  // by time
  std::vector<bool> used_;
  std::vector<std::size_t> file_row_;       // row of the file of each pose by time
  std::vector<std::size_t> sorted_of_row_;  // and back
};

/// A trajectory given for a log holds one pose per scan. `scans` is how many scans of the log are
/// known so far; before the end of the log (`log_ended` false) a trajectory may not have fewer
/// poses than that, at its end it must have exactly as many. \throws InputError naming the file.
void checkPosesPerScan(const std::string& trajectory_path, std::size_t poses, std::size_t scans,
                       bool log_ended);

}  // namespace landscape
