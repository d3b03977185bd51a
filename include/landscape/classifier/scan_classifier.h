#pragma once
/// \file scan_classifier.h  Classifies a stream of 2D scans, each against a window of its
/// neighbours, with bounded memory (only the window is kept).

#include <deque>
#include <functional>
#include <memory>
#include <vector>

#include "landscape/classifier/landscape_classifier.h"
#include "landscape/core/scan.h"
#include "landscape/core/windowed_stream.h"
#include "landscape/io/log_reader.h"

namespace landscape {

/// \brief A scan with the label of every beam (Invalid for beams without a return).
struct ClassifiedScan {
  Scan scan;
  std::vector<Label> beam_labels;
  WindowResult window;      ///< what the window's classification found
  double milliseconds = 0;  ///< classification time of this scan (tracks, graph, solve, labels)
};

/// Default window: 20 other scans (4 s of a 5 Hz scanner): slow walkers need the span.
constexpr std::size_t kDefaultWindow = 20;

/// \brief Feeds scans in file order; hands back each scan once its window is complete.
/// Offline (default) the window is the `window / 2` scans before and the rest after the scan;
/// online it is the `window` scans before (so a scan is classified as soon as it arrives).
/// Near the ends of the log the window takes what exists.
class ScanStreamClassifier {
 public:
  ScanStreamClassifier(const ClassifierParams& params, std::size_t window = kDefaultWindow,
                       bool online = false);
  ~ScanStreamClassifier();

  /// Adds the next scan; appends the scans that became ready to `ready`.
  void push(const Scan& scan, std::vector<ClassifiedScan>& ready);
  /// At the end of the log: classifies what is left.
  void finish(std::vector<ClassifiedScan>& ready);

  const ClassifierParams& params() const { return params_; }

 private:
  struct Entry;
  using Stream = WindowedStream<std::unique_ptr<Entry>>;
  void classify(const Entry& ref, const Stream::Window& window, std::vector<ClassifiedScan>& ready);
  /// The sensor pose the window uses for `scan`: the previous scan's, moved by the odometry step
  /// refined by matching the scan onto the previous one (where the match holds).
  Pose2D chainedPose(const Scan& scan, const std::vector<Eigen::Vector3f>& points);

  ClassifierParams params_;
  Stream stream_;  // the scans still needed
  // the previous scan, for chainedPose
  bool have_previous_ = false;
  Pose2D previous_sensor_;  // its odometry sensor pose
  Pose2D previous_pose_;    // its chained pose
  std::vector<Eigen::Vector3f> previous_points_;
};

/// Streams every scan of `reader` through `classifier` (finishing at the end of the log) and
/// hands each classified scan, in file order, to `on_scan`.
void classifyStream(LogReader& reader, ScanStreamClassifier& classifier,
                    const std::function<void(const ClassifiedScan&)>& on_scan);

/// The points of a scan's returns in its sensor frame (z = 0), and the beam of each.
void scanPoints(const Scan& scan, std::vector<Eigen::Vector3f>& points, std::vector<int>& beams);

/// A scan as a classification window member: points, pose, beam geometry and the sampling
/// distance of each point along its surface (the larger gap to the neighbouring beams that lie
/// on the same surface; r * beam step where a neighbour is across a depth jump or missing).
std::unique_ptr<IndexedScan> indexScan(const Scan& scan, std::vector<int>* beams = nullptr);

}  // namespace landscape
