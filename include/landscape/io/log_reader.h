#pragma once
/// \file log_reader.h  Streaming readers for 2D laser logs: CMU 16-833, CARMEN, DP-SLAM, ROS 1 bags.

#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "landscape/core/format.h"
#include "landscape/core/scan.h"

namespace landscape {

/// Receives one warning sentence ("FILE:LINE: ..."), e.g. an out-of-order timestamp.
using WarningHandler = std::function<void(const std::string&)>;
/// The readers' default handler prints this many warnings to stderr, then counts the rest and
/// says how many once at the end of the log.
constexpr std::size_t kWarningsShown = 3;

/// \brief Counts a reader gathers while streaming.
struct LogStats {
  std::size_t lines = 0;                  ///< lines read
  std::size_t scans = 0;                  ///< scans delivered
  std::size_t odometry_records = 0;       ///< stand-alone odometry records (O, ODOM, Odometry)
  std::size_t skipped_records = 0;        ///< records of other kinds (comments, NEFF, SYNC, ...)
  std::size_t timestamp_regressions = 0;  ///< scans whose time is before the previous scan's
  bool has_timestamps = true;             ///< false for formats without time (DP-SLAM)
  std::size_t bytes = 0;                  ///< decompressed bytes read
};

/// \brief Reads a laser log one scan at a time; memory does not grow with the file.
///
/// Units are converted at the reader: every Scan is in metres and radians. Bad input throws
/// landscape::InputError naming the file, the line and the problem. Scans whose timestamp is
/// earlier than the previous one are kept in file order and reported to the warning handler.
class LogReader {
 public:
  virtual ~LogReader() = default;

  /// Reads the next scan into `scan`; false at the end of the log.
  virtual bool next(Scan& scan) = 0;
  virtual Format format() const = 0;
  virtual const LogStats& stats() const = 0;
  /// PARAM records seen so far (CARMEN), name -> value.
  virtual const std::map<std::string, std::string>& params() const = 0;
  /// Replaces the default handler, which prints to stderr.
  virtual void setWarningHandler(WarningHandler handler) = 0;
};

/// Which topics of a ROS 1 bag to read; empty: the bag's only topic of the type.
struct BagTopics {
  std::string scan_topic;  ///< sensor_msgs/LaserScan
  std::string odom_topic;  ///< nav_msgs/Odometry (none in the bag: /tf)
};

/// Opens a laser log. With Format::Auto the format is detected from the content.
/// \throws InputError for a missing file, an unknown format or a non-log format.
std::unique_ptr<LogReader> openLog(const std::string& path, Format format = Format::Auto,
                                   const BagTopics& topics = {});

/// Robot pose -> laser pose constants of the formats (metres ahead of the robot centre).
/// A scan up to this much earlier than the one before it is kept with a warning (real logs
/// jitter: intel's largest step back is 0.86 s); a larger step back is an input error: the log
/// is corrupt or several logs were concatenated without shifting their time.
constexpr double kMaxTimestampRegression = 5.0;  // s

/// Largest laser offset from the robot centre a reader accepts (m), and largest laser range (m).
constexpr double kMaxLaserOffset = 10.0;
constexpr double kMaxLaserRange = 10000.0;

constexpr double kCmuLaserOffset = 0.25;
constexpr double kDpslamLaserOffset = 0.40;
/// CMU no-return reading: 8183 cm or more.
constexpr double kCmuNoReturnCm = 8183.0;
/// DP-SLAM no-return reading (within 1 cm of it).
constexpr double kDpslamNoReturn = 8.191;

/// True when a CARMEN range reading is one of the known no-return sentinels (81.8x/81.9x,
/// 50.0, 51.0-51.3, 32.76-32.77 m) or at or beyond `range_max` (when > 0).
bool carmenNoReturn(double range, double range_max);

}  // namespace landscape
