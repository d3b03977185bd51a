#pragma once
/// \file pose.h  Planar poses (x, y, yaw) and their link to PCL's sensor pose fields.

#include <Eigen/Geometry>
#include <cmath>

namespace landscape {

/// \brief A planar rigid transform: translation (metres) and yaw (radians).
struct Pose2D {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
};

/// Wraps an angle to (-pi, pi].
inline double normalizeAngle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a <= 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

/// a (+) b: the pose b, expressed in a's frame, mapped into a's parent frame.
inline Pose2D compose(const Pose2D& a, const Pose2D& b) {
  const double c = std::cos(a.theta), s = std::sin(a.theta);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, normalizeAngle(a.theta + b.theta)};
}

/// The inverse transform: compose(inverse(a), a) is the identity.
inline Pose2D inverse(const Pose2D& a) {
  const double c = std::cos(a.theta), s = std::sin(a.theta);
  return {-c * a.x - s * a.y, s * a.x - c * a.y, normalizeAngle(-a.theta)};
}

/// a^-1 (+) b: b relative to a.
inline Pose2D between(const Pose2D& a, const Pose2D& b) { return compose(inverse(a), b); }

/// The planar pose as a 3D rigid transform (z = 0, rotation about z).
inline Eigen::Isometry3d toIsometry3d(const Pose2D& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(p.x, p.y, 0.0);
  T.linear() = Eigen::AngleAxisd(p.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

/// PCL's `sensor_origin_` (x, y, z, 0) for a planar pose.
inline Eigen::Vector4f sensorOrigin(const Pose2D& p) {
  return Eigen::Vector4f(static_cast<float>(p.x), static_cast<float>(p.y), 0.0f, 0.0f);
}

/// PCL's `sensor_orientation_` for a planar pose (rotation about z by yaw).
inline Eigen::Quaternionf sensorOrientation(const Pose2D& p) {
  return Eigen::Quaternionf(Eigen::AngleAxisf(static_cast<float>(p.theta), Eigen::Vector3f::UnitZ()));
}

/// Yaw of a PCL sensor orientation (rotation about z; roll and pitch ignored).
inline double yawOf(const Eigen::Quaternionf& q) {
  const Eigen::Matrix3f R = q.toRotationMatrix();
  return std::atan2(static_cast<double>(R(1, 0)), static_cast<double>(R(0, 0)));
}

}  // namespace landscape
