#include "landscape/slam/slam3d.h"

namespace landscape {

RegistrationParams Slam3DParams::defaultRegistration() {
  RegistrationParams r;
  r.method = RegistrationMethod::Plane;
  r.voxel = 0.3;
  r.max_distance = 1.0;
  r.max_iterations = 30;
  return r;
}

Slam3D::Slam3D(const Slam3DParams& params) : params_(params) {}

std::vector<Eigen::Vector3f> Slam3D::submap() const {
  std::vector<Eigen::Vector3f> points;
  for (const Keyframe& k : keyframes_) points.insert(points.end(), k.points.begin(), k.points.end());
  return voxelDownsample(points, params_.submap_voxel);
}

Eigen::Isometry3d Slam3D::add(const std::vector<Eigen::Vector3f>& frame_points,
                              const Eigen::Isometry3d& odometry) {
  // returns on the vehicle move with the sensor: they would pull every match towards no motion
  std::vector<Eigen::Vector3f> static_points;
  static_points.reserve(frame_points.size());
  const float min_range_squared = static_cast<float>(params_.min_range * params_.min_range);
  for (const auto& p : frame_points)
    if (p.squaredNorm() >= min_range_squared) static_points.push_back(p);
  // the prediction: the last pose moved by the odometry's step
  Eigen::Isometry3d pose = frames_ == 0 ? odometry : last_pose_ * (last_odometry_.inverse() * odometry);
  if (!keyframes_.empty()) {
    const RegistrationResult r = registerClouds(static_points, submap(), params_.registration, pose);
    registration_ms_ += r.milliseconds;
    if (r.converged && r.inlier_ratio >= params_.min_inlier_ratio)
      pose = r.T_target_source;
    else
      ++rejected_;
  }
  ++frames_;
  last_odometry_ = odometry;
  last_pose_ = pose;
  // a keyframe when the sensor has moved or turned enough since the last one
  const bool first = keyframes_.empty();
  const Eigen::Isometry3d since =
      first ? Eigen::Isometry3d::Identity() : keyframes_.back().pose.inverse() * pose;
  if (first || since.translation().norm() >= params_.keyframe_distance ||
      Eigen::AngleAxisd(since.linear()).angle() >= params_.keyframe_rotation) {
    Keyframe k;
    k.pose = pose;
    const Eigen::Isometry3f T = pose.cast<float>();
    for (const auto& p : voxelDownsample(static_points, params_.submap_voxel)) k.points.push_back(T * p);
    keyframes_.push_back(std::move(k));
    ++keyframes_total_;
    if (keyframes_.size() > params_.submap_keyframes) keyframes_.pop_front();
  }
  return pose;
}

}  // namespace landscape
