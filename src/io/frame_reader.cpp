#include "landscape/io/frame_reader.h"

#include <filesystem>
#include <stdexcept>

#include "core/line_source.h"
#include "core/name_table.h"
#include "io/rosbag_reader.h"
#include "landscape/core/error.h"
#include "landscape/core/trajectory.h"
#include "landscape/io/scan_cloud.h"

namespace landscape {
namespace fs = std::filesystem;

namespace {

const NameTable<PointsFrame>& pointsFrameTable() {
  static const NameTable<PointsFrame> table = {
      {PointsFrame::Auto, "auto"}, {PointsFrame::World, "world"}, {PointsFrame::Sensor, "sensor"}};
  return table;
}

/// The frame a sequence's points are read in: the layout's convention unless the user chose.
/// \throws InputError for world-frame KITTI clouds (velodyne/*.bin are LiDAR-frame by definition).
PointsFrame resolvePointsFrame(const std::string& path, Format format, PointsFrame asked) {
  if (format == Format::DynamicMap) return asked == PointsFrame::Auto ? PointsFrame::World : asked;
  if (format == Format::CloudFolder) return asked == PointsFrame::Auto ? PointsFrame::Sensor : asked;
  if (asked == PointsFrame::World)
    throw InputError(path, 0,
                     "--points-frame world is for DynamicMap and cloud folders; " + formatName(format) +
                         " points are in the sensor frame");
  return PointsFrame::Sensor;
}

/// Rows of 12 numbers (a 3x4 row-major [R | t]), KITTI's poses.txt and calib.txt's "Tr:".
Eigen::Isometry3d parseKittiPose(const std::vector<std::string_view>& fields, std::size_t first,
                                 const LineSource& source) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 12; ++i)
    m(i / 4, i % 4) = parseNumber(fields[first + static_cast<std::size_t>(i)], source, "pose value");
  Eigen::Isometry3d pose;
  pose.matrix() = m;
  return pose;
}

/// KITTI's poses.txt (camera 0 poses), in the LiDAR frame when calib.txt gives Tr (velodyne to
/// camera 0): T_velodyne = Tr^-1 T_camera Tr.
/// `times.txt` of a KITTI sequence (one time in seconds a frame), when there is one: the frames'
/// stamps. \throws InputError naming the line.
std::vector<double> readKittiTimes(const std::string& folder, std::size_t frames) {
  const fs::path times = fs::path(folder) / "times.txt";
  std::vector<double> stamps;
  if (!fs::exists(times)) return stamps;
  LineSource source(times.string());
  std::vector<std::string_view> fields;
  std::string_view line;
  while (source.next(line)) {
    splitFields(line, fields);
    if (fields.empty()) continue;
    if (fields.size() != 1) throw InputError(times.string(), source.lineNumber(), "expected one time a line");
    const double t = parseNumber(fields[0], source, "time");
    if (!stamps.empty() && !(t > stamps.back()))
      throw InputError(times.string(), source.lineNumber(), "times must increase");
    stamps.push_back(t);
  }
  // the sample folders hold fewer frames than their drive's times.txt: its first ones
  if (stamps.size() < frames)
    throw InputError(times.string(), 0,
                     std::to_string(stamps.size()) + " times for " + std::to_string(frames) + " frames");
  stamps.resize(frames);
  return stamps;
}

std::vector<Eigen::Isometry3d> readKittiPoses(const std::string& folder) {
  const fs::path calib = fs::path(folder) / "calib.txt";
  Eigen::Isometry3d Tr = Eigen::Isometry3d::Identity();
  std::vector<std::string_view> fields;
  std::string_view line;
  if (fs::exists(calib)) {
    LineSource source(calib.string());
    while (source.next(line)) {
      splitFields(line, fields);
      if (fields.empty() || fields[0] != "Tr:") continue;
      if (fields.size() != 13) throw InputError(calib.string(), source.lineNumber(), "Tr: needs 12 numbers");
      Tr = parseKittiPose(fields, 1, source);
    }
  }
  const std::string path = (fs::path(folder) / "poses.txt").string();
  LineSource source(path);
  std::vector<Eigen::Isometry3d> poses;
  const Eigen::Isometry3d Tr_inverse = Tr.inverse();
  while (source.next(line)) {
    splitFields(line, fields);
    if (fields.empty()) continue;
    if (fields.size() != 12)
      throw InputError(
          path, source.lineNumber(),
          "pose line has " + std::to_string(fields.size()) + " numbers, expected 12 (3x4 row-major)");
    poses.push_back(Tr_inverse * parseKittiPose(fields, 0, source) * Tr);
  }
  return poses;
}

}  // namespace

std::string pointsFrameName(PointsFrame frame) { return nameIn(pointsFrameTable(), frame, "?"); }

std::vector<std::string> pointsFrameNames() { return namesIn(pointsFrameTable()); }

PointsFrame parsePointsFrame(const std::string& name) {
  return valueIn(pointsFrameTable(), name, "points frame");
}

bool isSequenceInput(const std::string& path, Format format, const BagTopics& topics) {
  if (format == Format::Auto) format = detectFormat(path);
  return isSequence(format) || (format == Format::RosBag && bagHoldsClouds(path, topics));
}

FrameReader::FrameReader(const std::string& path, Format format, const BagTopics& topics, PointsFrame points)
    : path_(path), format_(format == Format::Auto ? detectFormat(path) : format) {
  points_ = resolvePointsFrame(path, format_, points);
  if (format_ == Format::RosBag && bagHoldsClouds(path, topics)) {
    bag_ = std::make_unique<CloudBagReader>(path, topics);
  } else if (isLaserLog(format_)) {
    log_ = openLog(path, format_, topics);
  } else if (format_ == Format::DynamicMap) {
    files_ = listSequenceFrames(path, "pcd", {".pcd"});
  } else if (format_ == Format::KittiSequence) {
    files_ = listSequenceFrames(path, "velodyne", {".bin"});
    poses_ = readKittiPoses(path);
    stamps_ = readKittiTimes(path, files_.size());
    if (poses_.size() != files_.size())
      throw InputError((fs::path(path) / "poses.txt").string(), 0,
                       std::to_string(poses_.size()) + " poses for " + std::to_string(files_.size()) +
                           " clouds in velodyne/");
  } else if (format_ == Format::CloudFolder) {
    files_ = listSequenceFrames(path, "", {".pcd", ".ply"});
    const std::string tum = (fs::path(path) / "trajectory.tum").string();
    for (const StampedPose3& s : readTum3(tum)) {
      poses_.push_back(s.pose);
      stamps_.push_back(s.t);
    }
    if (poses_.size() != files_.size())
      throw InputError(
          tum, 0, std::to_string(poses_.size()) + " poses for " + std::to_string(files_.size()) + " clouds");
  } else {
    files_ = {path};
  }
}

FrameReader::~FrameReader() = default;

bool FrameReader::next(Frame& frame) {
  if (log_) {
    if (!log_->next(scan_)) return false;
    frame.index = scan_.index;
    frame.timestamp = scan_.timestamp;
    frame.beams = scan_.size();
    scanToCloud(scan_, frame.cloud);
    return true;
  }
  if (bag_) {
    if (!bag_->next(frame.cloud, frame.timestamp)) return false;
    frame.index = next_file_++;
    frame.beams = frame.cloud.size();
    frame.cloud.header.seq = static_cast<std::uint32_t>(frame.index);
    return true;
  }
  if (next_file_ == files_.size()) return false;
  const Format file_format = format_ == Format::DynamicMap      ? Format::Pcd
                             : format_ == Format::KittiSequence ? Format::Kitti
                             : format_ == Format::CloudFolder   ? Format::Auto
                                                                : format_;
  frame.cloud = loadCloud(files_[next_file_], file_format);
  if (!poses_.empty()) {  // the trajectory's pose replaces the file's VIEWPOINT
    const Eigen::Isometry3f pose = poses_[next_file_].cast<float>();
    frame.cloud.sensor_origin_ =
        Eigen::Vector4f(pose.translation().x(), pose.translation().y(), pose.translation().z(), 0.0f);
    frame.cloud.sensor_orientation_ = Eigen::Quaternionf(pose.linear()).normalized();
  }
  if (points_ == PointsFrame::World) intoSensorFrame(frame.cloud);
  frame.index = next_file_;
  frame.timestamp = stamps_.empty() ? static_cast<double>(next_file_) : stamps_[next_file_];
  frame.beams = frame.cloud.size();
  frame.cloud.header.seq = static_cast<std::uint32_t>(next_file_);
  ++next_file_;
  return true;
}

}  // namespace landscape
