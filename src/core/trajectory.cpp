#include "landscape/core/trajectory.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "core/atomic_output.h"
#include "core/line_source.h"
#include "landscape/core/error.h"
#include "landscape/core/scan.h"

namespace landscape {

void writeTum(const std::string& path, const Trajectory& trajectory) {
  std::string text;
  char line[256];
  for (const auto& s : trajectory) {
    const double h = 0.5 * s.pose.theta;
    std::snprintf(line, sizeof line, "%.6f %.6f %.6f 0 0 0 %.9f %.9f\n", s.t, s.pose.x, s.pose.y, std::sin(h),
                  std::cos(h));
    text += line;
  }
  writeTextAtomic(path, text);
}

void writeTum(const std::string& path, const Trajectory3& trajectory) {
  std::string text;
  char line[256];
  for (const auto& s : trajectory) {
    const Eigen::Vector3d& p = s.pose.translation();
    const Eigen::Quaterniond q(s.pose.linear());
    std::snprintf(line, sizeof line, "%.6f %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n", s.t, p.x(), p.y(), p.z(),
                  q.x(), q.y(), q.z(), q.w());
    text += line;
  }
  writeTextAtomic(path, text);
}

void writeKittiPoses(const std::string& path, const Trajectory3& trajectory) {
  std::string text;
  char line[320];
  for (const auto& s : trajectory) {
    const Eigen::Matrix4d m = s.pose.matrix();
    std::snprintf(line, sizeof line, "%.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", m(0, 0),
                  m(0, 1), m(0, 2), m(0, 3), m(1, 0), m(1, 1), m(1, 2), m(1, 3), m(2, 0), m(2, 1), m(2, 2),
                  m(2, 3));
    text += line;
  }
  writeTextAtomic(path, text);
}

Trajectory3 toTrajectory3(const Trajectory& trajectory) {
  Trajectory3 out;
  out.reserve(trajectory.size());
  for (const auto& s : trajectory) out.push_back({s.t, toIsometry3d(s.pose)});
  return out;
}

double ate3d(const std::vector<Eigen::Vector3d>& predicted, const std::vector<Eigen::Vector3d>& truth) {
  if (predicted.size() != truth.size() || predicted.empty())
    throw std::invalid_argument("ate3d: " + std::to_string(predicted.size()) + " predicted and " +
                                std::to_string(truth.size()) + " true positions");
  Eigen::Matrix3Xd a(3, predicted.size()), b(3, truth.size());
  for (std::size_t i = 0; i < predicted.size(); ++i) {
    a.col(static_cast<Eigen::Index>(i)) = predicted[i];
    b.col(static_cast<Eigen::Index>(i)) = truth[i];
  }
  const Eigen::Matrix4d T = predicted.size() >= 3 ? Eigen::umeyama(a, b, false) : Eigen::Matrix4d::Identity();
  double sum = 0.0;
  for (std::size_t i = 0; i < predicted.size(); ++i)
    sum += ((T.topLeftCorner<3, 3>() * predicted[i] + T.topRightCorner<3, 1>()) - truth[i]).squaredNorm();
  return std::sqrt(sum / static_cast<double>(predicted.size()));
}

Trajectory readTum(const std::string& path) {
  Trajectory trajectory;
  for (const StampedPose3& s : readTum3(path)) {
    const Eigen::Matrix3d R = s.pose.linear();
    trajectory.push_back(
        {s.t, {s.pose.translation().x(), s.pose.translation().y(), std::atan2(R(1, 0), R(0, 0))}});
  }
  return trajectory;
}

Trajectory3 readTum3(const std::string& path) {
  LineSource source(path);
  std::vector<std::string_view> fields;
  std::string_view line;
  Trajectory3 trajectory;
  while (source.next(line)) {
    splitFields(line, fields);
    if (fields.empty() || fields[0][0] == '#') continue;
    if (fields.size() != 8)
      throw InputError(
          path, source.lineNumber(),
          "TUM line has " + std::to_string(fields.size()) + " fields, expected 8 (t x y z qx qy qz qw)");
    double v[8];
    for (int i = 0; i < 8; ++i) v[i] = parseNumber(fields[i], source, "TUM value");
    // a pose of 1e308 gave ATE inf with exit 0 (issue #21)
    for (int i = 1; i < 4; ++i)
      if (std::abs(v[i]) > kMaxCoordinate)
        throw InputError(path, source.lineNumber(),
                         "position " + std::string(fields[i].substr(0, 24)) +
                             " m is out of range (at most 1e6 m from the origin)");
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 1e-3)
      throw InputError(path, source.lineNumber(), "quaternion is not unit length");
    StampedPose3 s;
    s.t = v[0];
    s.pose.linear() = q.normalized().toRotationMatrix();
    s.pose.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    trajectory.push_back(s);
  }
  if (source.lineNumber() == 0) throw InputError(path, 0, "empty file");
  return trajectory;
}

Trajectory relativeToFirst(const Trajectory& trajectory) {
  Trajectory out;
  if (trajectory.empty()) return out;
  const Pose2D first_inv = inverse(trajectory.front().pose);
  out.reserve(trajectory.size());
  for (const auto& s : trajectory) out.push_back({s.t, compose(first_inv, s.pose)});
  return out;
}

Trajectory tumOrder(const Trajectory& trajectory, double rate, TumStamping* how, bool stamps_known) {
  TumStamping local;
  TumStamping& h = how ? *how : local;
  h = TumStamping();
  Trajectory out = trajectory;
  if (out.empty()) return out;
  std::vector<double> stamps;
  for (const auto& s : out) stamps.push_back(s.t);
  std::sort(stamps.begin(), stamps.end());
  const auto distinct = static_cast<std::size_t>(std::unique(stamps.begin(), stamps.end()) - stamps.begin());
  if (!stamps_known || (out.size() > 1 && 2 * distinct < out.size())) {
    h.invented = true;
    for (std::size_t i = 0; i < out.size(); ++i) out[i].t = static_cast<double>(i) / rate;
    return out;
  }
  for (std::size_t i = 1; i < out.size(); ++i) h.reordered += out[i].t < out[i - 1].t ? 1 : 0;
  std::stable_sort(out.begin(), out.end(),
                   [](const StampedPose& a, const StampedPose& b) { return a.t < b.t; });
  for (std::size_t i = 1; i < out.size(); ++i)
    if (out[i].t <= out[i - 1].t) {
      out[i].t = out[i - 1].t + kTieStep;
      ++h.ties;
    }
  if (h.reordered > 0) out = relativeToFirst(out);
  return out;
}

ScanPoses::ScanPoses(const Trajectory& trajectory) : poses_(trajectory), used_(trajectory.size(), false) {
  file_row_.resize(poses_.size());
  for (std::size_t i = 0; i < file_row_.size(); ++i) file_row_[i] = i;
  std::stable_sort(file_row_.begin(), file_row_.end(),
                   [&](std::size_t a, std::size_t b) { return trajectory[a].t < trajectory[b].t; });
  sorted_of_row_.resize(poses_.size());
  for (std::size_t i = 0; i < file_row_.size(); ++i) {
    poses_[i] = trajectory[file_row_[i]];
    sorted_of_row_[file_row_[i]] = i;
  }
}

const Pose2D* ScanPoses::find(std::size_t index, double stamp) {
  auto it = std::lower_bound(poses_.begin(), poses_.end(), stamp - kStampTolerance,
                             [](const StampedPose& p, double t) { return p.t < t; });
  for (; it != poses_.end() && it->t <= stamp + kStampTolerance; ++it) {
    const auto k = static_cast<std::size_t>(it - poses_.begin());
    if (!used_[k]) {
      used_[k] = true;
      return &it->pose;
    }
  }
  // no pose carries the stamp: the scan's own row
  if (index >= sorted_of_row_.size()) return nullptr;
  const std::size_t k = sorted_of_row_[index];
  if (used_[k]) return nullptr;
  used_[k] = true;
  return &poses_[k].pose;
}

void checkPosesPerScan(const std::string& trajectory_path, std::size_t poses, std::size_t scans,
                       bool log_ended) {
  if (!log_ended && poses < scans)
    throw InputError(trajectory_path, poses,
                     "the trajectory has " + std::to_string(poses) +
                         " poses but the log has more scans (one pose per scan)");
  if (log_ended && poses != scans)
    throw InputError(trajectory_path, poses,
                     "the trajectory has " + std::to_string(poses) + " poses for a log of " +
                         std::to_string(scans) + " scans (one pose per scan)");
}

}  // namespace landscape
