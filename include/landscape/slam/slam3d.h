#pragma once
/// \file slam3d.h  LiDAR odometry on the static points of a 3D sequence: every frame registered
/// (6-DoF) onto a submap of the last keyframes, seeded by the frame's odometry.

#include <Eigen/Geometry>
#include <deque>
#include <vector>

#include "landscape/registration/registration.h"

namespace landscape {

/// \brief The 3D front end's settings.
struct Slam3DParams {
  RegistrationParams registration = defaultRegistration();
  double keyframe_distance = 1.0;     ///< m travelled (or keyframe_rotation turned) between keyframes
  double keyframe_rotation = 0.2;     ///< rad
  std::size_t submap_keyframes = 10;  ///< keyframes in the submap a frame is registered onto
  double submap_voxel = 0.2;          ///< m: the submap keeps one point per voxel
  double min_inlier_ratio = 0.3;      ///< below: the registration is rejected, the odometry kept
  double min_range = 0.0;             ///< m: closer points (the vehicle's own returns) are not registered
  /// Point-to-plane ICP, 0.3 m voxels, correspondences within 1 m.
  static RegistrationParams defaultRegistration();
};

/// \brief Frame-to-submap LiDAR odometry (the scan-to-submap front end of the SLAM issue in 3D).
class Slam3D {
 public:
  explicit Slam3D(const Slam3DParams& params = Slam3DParams());

  /// One frame: its static points (sensor frame) and its odometry pose (the sensor in the
  /// odometry frame). Returns the sensor's pose in the map frame (the first frame's pose is the
  /// first odometry pose).
  Eigen::Isometry3d add(const std::vector<Eigen::Vector3f>& static_points, const Eigen::Isometry3d& odometry);

  std::size_t frames() const { return frames_; }
  std::size_t keyframes() const { return keyframes_total_; }
  std::size_t rejected() const { return rejected_; }
  double registrationMilliseconds() const { return registration_ms_; }

 private:
  struct Keyframe {
    Eigen::Isometry3d pose;
    std::vector<Eigen::Vector3f> points;  ///< map frame, downsampled
  };
  std::vector<Eigen::Vector3f> submap() const;

  Slam3DParams params_;
  std::deque<Keyframe> keyframes_;
  Eigen::Isometry3d last_odometry_ = Eigen::Isometry3d::Identity(),
                    last_pose_ = Eigen::Isometry3d::Identity();
  std::size_t frames_ = 0, keyframes_total_ = 0, rejected_ = 0;
  double registration_ms_ = 0.0;
};

}  // namespace landscape
