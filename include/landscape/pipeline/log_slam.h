#pragma once
/// \file log_slam.h  2D SLAM over a laser log, both passes: every scan classified against its
/// window, Slam2D on the static points, then the occupancy map built from the log a second time
/// at the final poses (no scan is kept in memory).

#include <string>

#include "landscape/classifier/scan_classifier.h"
#include "landscape/core/trajectory.h"
#include "landscape/io/log_reader.h"
#include "landscape/pipeline/map_products.h"
#include "landscape/slam/slam2d.h"

namespace landscape {

/// Which trajectory files a run writes: trajectory.tum always, trajectory.txt (KITTI) too.
enum class TrajectoryFormat { Tum, Kitti };
std::vector<std::string> trajectoryFormatNames();
TrajectoryFormat parseTrajectoryFormat(const std::string& name);  ///< \throws std::invalid_argument
std::string trajectoryFormatName(TrajectoryFormat format);

struct LogSlamParams {
  Format format = Format::Auto;
  BagTopics topics;
  std::size_t window = kDefaultWindow;  ///< classification window, scans
  bool filter = true;                   ///< false: every return static, no classification
  bool odometry_only = false;           ///< the raw odometry as the trajectory
  double scan_rate = kDefaultScanRate;
  TrajectoryFormat trajectory_format = TrajectoryFormat::Tum;
  ClassifierParams classifier;
  SlamParams slam;
  MapOutputParams map;
  /// Receives the run's warning sentences; none: "landscape: warning: ..." on stderr (the readers'
  /// default, which prints a few of each kind and counts the rest).
  WarningHandler warnings;
};

/// \brief What a 2D SLAM run produced (its files are in the output folder).
struct LogSlamResult {
  Trajectory trajectory;  ///< one pose per scan in log order, robot base, the first at the origin
  TumStamping stamping;   ///< how trajectory.tum was stamped
  std::size_t scans = 0, valid_beams = 0, dynamic_beams = 0, abstained_windows = 0;
  double log_duration = 0.0;  ///< s, last minus first stamp of trajectory.tum (i / scan_rate when invented)
  double classify_ms = 0.0, map_ms = 0.0, total_ms = 0.0;
  SlamSummary slam;
  MapOutputSummary map;
  std::string summary_json;  ///< what summary.json holds
};

/// \brief `landscape slam LOG`: writes trajectory.tum (+ trajectory.txt), labels.csv,
/// summary.json and the map products into the output folder, all or nothing.
class LogSlamPipeline {
 public:
  explicit LogSlamPipeline(LogSlamParams params) : params_(std::move(params)) {}
  /// `input` must be a file (it is read twice). \throws InputError, OutputError.
  LogSlamResult run(const std::string& input, const std::string& out_folder);

 private:
  LogSlamParams params_;
};

}  // namespace landscape
