/// Streaming readers for the CMU, CARMEN and DP-SLAM laser log formats
/// (formats as described in ../shared/data/README.md).
#include <cmath>
#include <iostream>
#include <sstream>
#include <string_view>
#include <vector>

#include "core/line_source.h"
#include "io/rosbag_reader.h"
#include "landscape/core/error.h"
#include "landscape/io/log_reader.h"

namespace landscape {
namespace {

bool equalsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

/// Shared machinery: lines, fields, stats, timestamp order, warnings.
class TextLogReader : public LogReader {
 public:
  explicit TextLogReader(const std::string& path) : source_(path) {
    // the first kWarningsShown on stderr, the rest counted once when the log ends
    warn_ = [this](const std::string& message) {
      if (++default_warnings_ <= kWarningsShown) std::cerr << "landscape: warning: " << message << "\n";
    };
  }

  bool next(Scan& scan) override {
    std::string_view line;
    while (source_.next(line)) {
      ++stats_.lines;
      splitFields(line, fields_);
      if (fields_.empty()) continue;
      if (!parseRecord(scan)) continue;
      scan.index = stats_.scans++;
      scan.line = source_.lineNumber();
      if (!stats_.has_timestamps) scan.timestamp = static_cast<double>(scan.index);
      checkPose(scan.odometry, "robot");
      checkPose(scan.sensor, "laser");
      checkTimestamp(scan);
      stats_.bytes = source_.bytesRead();
      return true;
    }
    stats_.bytes = source_.bytesRead();
    if (default_warnings_ > kWarningsShown) {
      std::cerr << "landscape: warning: " << source_.path() << ": " << default_warnings_ - kWarningsShown
                << " more warnings like these\n";
      default_warnings_ = kWarningsShown;  // said once
    }
    if (stats_.lines == 0) fail(0, "empty file");
    // a log without one scan is the wrong file or the wrong --format (a CARMEN reader skips
    // the records it does not know, so a CMU log read as CARMEN would be "empty")
    if (stats_.scans == 0)
      fail(0, "no laser scans in " + std::to_string(stats_.lines) + " lines (not a " + formatName(format()) +
                  " log? check --format)");
    return false;
  }

  const LogStats& stats() const override { return stats_; }
  const std::map<std::string, std::string>& params() const override { return params_; }
  void setWarningHandler(WarningHandler handler) override { warn_ = std::move(handler); }

 protected:
  /// Parses the record in fields_; true when it produced a scan.
  virtual bool parseRecord(Scan& scan) = 0;

  [[noreturn]] void fail(std::size_t line, const std::string& problem) const {
    throw InputError(source_.path(), line, problem);
  }
  [[noreturn]] void fail(const std::string& problem) const { fail(source_.lineNumber(), problem); }

  void expectFields(std::size_t expected, const char* record) const {
    if (fields_.size() != expected) {
      std::ostringstream os;
      os << record << " record has " << fields_.size() << " fields, expected " << expected;
      if (fields_.size() < expected) os << " (truncated line?)";
      fail(os.str());
    }
  }

  double number(std::size_t field, const char* name) const {
    return parseNumber(fields_[field], source_, name);
  }

  /// A range reading; negative values are errors.
  double range(std::size_t field, std::size_t beam) const {
    const double r = parseNumber(fields_[field], source_, "range");
    if (r < 0.0) fail("negative range " + std::string(fields_[field]) + " at beam " + std::to_string(beam));
    return r;
  }

  void resizeScan(Scan& scan, std::size_t beams) const {
    scan.ranges.resize(beams);
    scan.hit.resize(beams);
  }

  LineSource source_;
  std::vector<std::string_view> fields_;
  LogStats stats_;
  std::map<std::string, std::string> params_;

 private:
  /// Finite numbers far beyond any building or city (1e300 cm parses) would overflow the float
  /// points, the map keys and the pose graph downstream: out of range is an input error.
  void checkPose(const Pose2D& pose, const char* what) const {
    for (double v : {pose.x, pose.y})
      if (std::abs(v) > kMaxCoordinate) {
        std::ostringstream os;
        os << what << " position " << v << " m is out of range (at most " << kMaxCoordinate
           << " m from the origin)";
        fail(os.str());
      }
  }

  void checkTimestamp(const Scan& scan) {
    if (stats_.has_timestamps && stats_.scans > 1 && scan.timestamp < last_timestamp_) {
      ++stats_.timestamp_regressions;
      std::ostringstream os;
      os.precision(17);
      if (last_timestamp_ - scan.timestamp > kMaxTimestampRegression) {
        os << "timestamp " << scan.timestamp << " goes back " << last_timestamp_ - scan.timestamp
           << " s from the previous scan's (more than " << kMaxTimestampRegression
           << " s: concatenated logs?)";
        fail(os.str());
      }
      os << source_.path() << ":" << source_.lineNumber() << ": timestamp " << scan.timestamp
         << " is earlier than the previous scan's " << last_timestamp_ << "; kept in file order";
      warn_(os.str());
    }
    last_timestamp_ = scan.timestamp;
  }

  WarningHandler warn_;
  std::size_t default_warnings_ = 0;
  double last_timestamp_ = 0.0;
};

// ---- CMU 16-833 ---------------------------------------------------------------------------
/// `O x y theta ts` and `L x y theta xl yl thetal r1..r180 ts`; x, y, ranges in centimetres.
class CmuReader final : public TextLogReader {
 public:
  static constexpr std::size_t kBeams = 180;
  using TextLogReader::TextLogReader;
  Format format() const override { return Format::Cmu; }

 protected:
  bool parseRecord(Scan& scan) override {
    const std::string_view kind = fields_[0];
    if (kind == "O") {
      expectFields(5, "O (odometry)");
      for (std::size_t i = 1; i < 5; ++i) number(i, "odometry value");
      ++stats_.odometry_records;
      return false;
    }
    if (kind != "L")
      fail("unknown record type '" + std::string(kind.substr(0, 16)) + "' (CMU logs have O and L)");
    expectFields(7 + kBeams + 1, "L (laser)");
    scan.odometry = {number(1, "x") / 100.0, number(2, "y") / 100.0, normalizeAngle(number(3, "theta"))};
    scan.sensor = {number(4, "laser x") / 100.0, number(5, "laser y") / 100.0,
                   normalizeAngle(number(6, "laser theta"))};
    scan.timestamp = number(7 + kBeams, "timestamp");
    // Beam i (0-based) points at thetal - 90 deg + i deg: right to left, 1 degree apart.
    scan.angle_min = static_cast<float>(-M_PI / 2.0);
    scan.angle_increment = static_cast<float>(M_PI / 180.0);
    scan.range_max = static_cast<float>(kCmuNoReturnCm / 100.0);
    resizeScan(scan, kBeams);
    for (std::size_t i = 0; i < kBeams; ++i) {
      const double cm = range(7 + i, i);
      scan.hit[i] = (cm > 0.0 && cm < kCmuNoReturnCm) ? 1 : 0;
      scan.ranges[i] = static_cast<float>(cm / 100.0);
    }
    return true;
  }
};

// ---- CARMEN -------------------------------------------------------------------------------
/// The no-return reading assumed until a file shows its own sentinel (SICK LMS: 81.83 m).
constexpr float kCarmenDefaultRangeMax = 81.83f;

class CarmenReader final : public TextLogReader {
 public:
  using TextLogReader::TextLogReader;
  Format format() const override { return Format::Carmen; }

 protected:
  bool parseRecord(Scan& scan) override {
    const std::string_view kind = fields_[0];
    if (kind[0] == '#') {
      ++stats_.skipped_records;
      return false;
    }
    if (kind == "PARAM") return parseParam();
    if (kind == "ODOM") {
      expectFields(10, "ODOM");
      for (std::size_t i = 1; i < 7; ++i) number(i, "odometry value");
      ++stats_.odometry_records;
      return false;
    }
    if (kind == "FLASER")
      return parseOldLaser(scan, paramOr("robot_frontlaser_offset", 0.0), 0.0,
                           paramOr("robot_front_laser_max", 0.0));
    if (kind == "RLASER")
      return parseOldLaser(scan, -paramOr("robot_rearlaser_offset", 0.0), M_PI,
                           paramOr("robot_rear_laser_max", 0.0));
    if (kind == "ROBOTLASER1") return parseRobotLaser(scan);
    ++stats_.skipped_records;  // NEFF, SYNC, TRUEPOS, ... carry nothing a scan needs
    return false;
  }

 private:
  bool parseParam() {
    if (fields_.size() < 3)
      fail("PARAM record has " + std::to_string(fields_.size()) + " fields, expected at least 3");
    const std::string name(fields_[1]), value(fields_[2]);
    checkNumericParam(name, value);
    params_[name] = value;
    return false;
  }

  /// The PARAMs the reader uses must be numbers it can use: a NaN laser offset passed and broke
  /// every stage after the reader (issue #21: slam died in std::vector, classify found nothing,
  /// convert wrote VIEWPOINT nan).
  void checkNumericParam(const std::string& name, const std::string& value) const {
    const bool offset = name == "robot_frontlaser_offset" || name == "robot_rearlaser_offset";
    const bool range = name == "robot_front_laser_max" || name == "robot_rear_laser_max";
    if (!offset && !range) return;
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (end == value.c_str() || *end != '\0' || !std::isfinite(v))
      fail("PARAM " + name + " is '" + value.substr(0, 40) + "', not a finite number");
    if (offset && std::abs(v) > kMaxLaserOffset)
      fail("PARAM " + name + " " + value.substr(0, 40) + " m is out of range (at most 10 m)");
    if (range && !(v >= 0 && v <= kMaxLaserRange))
      fail("PARAM " + name + " " + value.substr(0, 40) + " m is out of range (0 to 10000 m)");
  }

  double paramOr(const std::string& name, double fallback) const {
    const auto it = params_.find(name);
    if (it == params_.end()) return fallback;
    try {
      return std::stod(it->second);
    } catch (const std::exception&) {
      return fallback;
    }
  }

  /// `FLASER n r1..rn x y theta odom_x odom_y odom_theta ipc_ts host logger_ts` (n + 11 fields).
  /// The laser sits `offset` metres ahead of the robot, turned by `yaw` (pi for RLASER);
  /// beams span 180 degrees counterclockwise from -90 degrees.
  bool parseOldLaser(Scan& scan, double offset, double yaw, double range_max) {
    if (fields_.size() < 2) fail(std::string(fields_[0]) + " record without a beam count");
    const std::size_t n = parseCount(fields_[1], source_, "beam count");
    if (n == 0 || n > 100000) fail("beam count " + std::to_string(n) + " out of range 1..100000");
    expectFields(n + 11, std::string(fields_[0]).c_str());
    const std::size_t p = 2 + n;
    scan.odometry = {number(p + 3, "odom_x"), number(p + 4, "odom_y"),
                     normalizeAngle(number(p + 5, "odom_theta"))};
    for (std::size_t i = p; i < p + 3; ++i) number(i, "pose value");
    scan.sensor = compose(scan.odometry, {offset, 0.0, yaw});
    scan.timestamp = number(p + 6, "timestamp");
    scan.angle_min = static_cast<float>(-M_PI / 2.0);
    scan.angle_increment = static_cast<float>(halfCircleBeamStep(n));
    resizeScan(scan, n);
    for (std::size_t i = 0; i < n; ++i) {
      const double r = range(2 + i, i);
      scan.ranges[i] = static_cast<float>(r);
      scan.hit[i] = (r > 0.0 && !carmenNoReturn(r, range_max)) ? 1 : 0;
      if (!scan.hit[i] && r > 0.0) no_return_reading_ = std::max(no_return_reading_, scan.ranges[i]);
    }
    // The file's no-return reading: the PARAM when given, else the sentinel seen so far.
    scan.range_max = range_max > 0.0             ? static_cast<float>(range_max)
                     : no_return_reading_ > 0.0f ? no_return_reading_
                                                 : kCarmenDefaultRangeMax;
    return true;
  }

  float no_return_reading_ = 0.0f;  // largest no-return sentinel seen in the file

  /// `ROBOTLASER1 type start_angle fov resolution max_range accuracy remission_mode
  ///  n r1..rn m e1..em laser_x laser_y laser_theta robot_x robot_y robot_theta
  ///  tv rv forward_safety side_safety turn_axis ts host logger_ts` (n + m + 24 fields).
  bool parseRobotLaser(Scan& scan) {
    if (fields_.size() < 9)
      fail("ROBOTLASER1 record has " + std::to_string(fields_.size()) + " fields, too few");
    const std::size_t n = parseCount(fields_[8], source_, "beam count");
    if (n == 0 || n > 100000 || fields_.size() < 10 + n) fail("ROBOTLASER1 beam count does not fit the line");
    const std::size_t m = parseCount(fields_[9 + n], source_, "remission count");
    if (m > 100000) fail("ROBOTLASER1 remission count out of range");
    expectFields(n + m + 24, "ROBOTLASER1");
    scan.angle_min = static_cast<float>(number(2, "start_angle"));
    scan.angle_increment = static_cast<float>(number(4, "angular_resolution"));
    const double range_max = number(5, "maximum_range");
    const std::size_t p = 10 + n + m;
    scan.sensor = {number(p, "laser_x"), number(p + 1, "laser_y"),
                   normalizeAngle(number(p + 2, "laser_theta"))};
    scan.odometry = {number(p + 3, "robot_x"), number(p + 4, "robot_y"),
                     normalizeAngle(number(p + 5, "robot_theta"))};
    scan.timestamp = number(p + 11, "timestamp");
    scan.range_max = static_cast<float>(range_max);
    resizeScan(scan, n);
    for (std::size_t i = 0; i < n; ++i) {
      const double r = range(9 + i, i);
      scan.ranges[i] = static_cast<float>(r);
      scan.hit[i] = (r > 0.0 && r < range_max) ? 1 : 0;
    }
    return true;
  }
};

// ---- DP-SLAM ------------------------------------------------------------------------------
/// `Odometry x y theta` and `Laser n r1..rn` strictly alternate (mixed-case keywords, metres,
/// no timestamps); the laser is 0.40 m ahead of the pivot and spans -90..+90 degrees.
class DpslamReader final : public TextLogReader {
 public:
  explicit DpslamReader(const std::string& path) : TextLogReader(path) { stats_.has_timestamps = false; }
  Format format() const override { return Format::Dpslam; }

 protected:
  bool parseRecord(Scan& scan) override {
    const std::string_view kind = fields_[0];
    if (equalsIgnoreCase(kind, "Odometry")) {
      expectFields(4, "Odometry");
      odometry_ = {number(1, "x"), number(2, "y"), normalizeAngle(number(3, "theta"))};
      have_odometry_ = true;
      ++stats_.odometry_records;
      return false;
    }
    if (!equalsIgnoreCase(kind, "Laser"))
      fail("unknown record type '" + std::string(kind.substr(0, 16)) +
           "' (DP-SLAM logs have Odometry and Laser)");
    if (!have_odometry_) fail("Laser record before any Odometry record");
    if (fields_.size() < 2) fail("Laser record without a beam count");
    const std::size_t n = parseCount(fields_[1], source_, "beam count");
    if (n < 2 || n > 100000) fail("beam count " + std::to_string(n) + " out of range 2..100000");
    expectFields(n + 2, "Laser");
    scan.odometry = odometry_;
    scan.sensor = compose(odometry_, {kDpslamLaserOffset, 0.0, 0.0});
    scan.angle_min = static_cast<float>(-M_PI / 2.0);
    scan.angle_increment = static_cast<float>(M_PI / static_cast<double>(n - 1));
    scan.range_max = static_cast<float>(kDpslamNoReturn);
    resizeScan(scan, n);
    for (std::size_t i = 0; i < n; ++i) {
      const double r = range(2 + i, i);
      scan.ranges[i] = static_cast<float>(r);
      scan.hit[i] = (r > 0.0 && std::abs(r - kDpslamNoReturn) > 0.01 && r < kDpslamNoReturn) ? 1 : 0;
    }
    return true;
  }

 private:
  Pose2D odometry_;
  bool have_odometry_ = false;
};

}  // namespace

bool carmenNoReturn(double range, double range_max) {
  if (range_max > 0.0 && range >= range_max) return true;
  if (range >= 81.8) return true;                       // SICK LMS 8183 cm family (81.83, 81.87, 81.91)
  if (std::abs(range - 50.0) < 0.005) return true;      // aces, acapulco
  if (range >= 51.0 && range <= 51.3) return true;      // infinite-corridor, acapulco (51.05-51.25)
  if (range >= 32.755 && range <= 32.775) return true;  // orebro (32.76, 32.77)
  return false;
}

std::unique_ptr<LogReader> openLog(const std::string& path, Format format, const BagTopics& topics) {
  if (format == Format::Auto) format = detectFormat(path);
  switch (format) {
    case Format::RosBag:
      return openRosBag(path, topics);
    case Format::Cmu:
      return std::make_unique<CmuReader>(path);
    case Format::Carmen:
      return std::make_unique<CarmenReader>(path);
    case Format::Dpslam:
      return std::make_unique<DpslamReader>(path);
    default:
      throw InputError(path, 0, "format '" + formatName(format) + "' is a point cloud, not a laser log");
  }
}

}  // namespace landscape
