// 2D SLAM over a laser log, both passes (see log_slam.h).
#include "landscape/pipeline/log_slam.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/atomic_output.h"
#include "core/name_table.h"
#include "landscape/core/error.h"
#include "landscape/core/progress.h"
#include "pipeline/common.h"

namespace landscape {
namespace {

const NameTable<TrajectoryFormat> kTrajectoryFormats = {{TrajectoryFormat::Tum, "tum"},
                                                        {TrajectoryFormat::Kitti, "kitti"}};

/// One warning when trajectory.tum's stamps are not the log's scan stamps in log order.
void warnAboutStamps(const WarningHandler& warn, const std::string& input, const TumStamping& s,
                     double rate) {
  char text[512];
  if (s.invented)
    std::snprintf(text, sizeof text,
                  "%s: the scans carry no usable timestamps (none, or fewer than half distinct); "
                  "trajectory.tum is stamped at %g scans/s (--scan-rate)",
                  input.c_str(), rate);
  else if (s.reordered > 0 || s.ties > 0)
    std::snprintf(text, sizeof text,
                  "%s: %zu scans are earlier than the scan before them and %zu share a stamp; "
                  "trajectory.tum lists the poses by time (ties %g s apart)",
                  input.c_str(), s.reordered, s.ties, kTieStep);
  else
    return;
  warn(text);
}

/// Each closure that passed registration: its two scans, how far it moved the later keyframe (m,
/// rad), and whether the optimised graph kept it.
nlohmann::json closuresJson(const std::vector<LoopClosureRecord>& closures) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& c : closures)
    out.push_back({{"from_scan", c.from_scan},
                   {"to_scan", c.to_scan},
                   {"shift_m", c.shift},
                   {"turn_rad", c.turn},
                   {"kept", c.kept}});
  return out;
}

nlohmann::json summaryJson(const std::string& input, const LogSlamParams& p, const LogSlamResult& r) {
  const SlamSummary& s = r.slam;
  const double seconds = r.total_ms / 1000.0;
  return {
      {"input", input},
      {"scans", r.scans},
      {"filter", p.filter},
      {"odometry_only", p.odometry_only},
      {"classifier",
       {{"valid_beams", r.valid_beams},
        {"dynamic_beams", r.dynamic_beams},
        {"dynamic_fraction",
         r.valid_beams ? static_cast<double>(r.dynamic_beams) / static_cast<double>(r.valid_beams) : 0.0},
        {"abstained_windows", r.abstained_windows},
        {"window_reach_m", p.classifier.window_reach},
        {"min_window", p.classifier.min_window}}},
      {"keyframes", s.keyframes},
      {"matches_rejected", s.matches_rejected},
      {"motion_check",
       {{"failed", s.motion_checks_failed},
        {"unsupported", s.matches_unsupported},
        {"overruled", s.motion_checks_overruled}}},
      {"loop_closures",
       {{"accepted", s.loops_accepted},
        {"rejected", s.loops_rejected},
        {"inconsistent", s.loops_inconsistent},
        {"optimisations", s.optimisations},
        {"closures", closuresJson(s.closures)}}},
      {"time_ms",
       {{"classify", r.classify_ms},
        {"match", s.match_ms},
        {"loops", s.loop_ms},
        {"optimise", s.optimise_ms},
        {"refine", s.refine_ms},
        {"map", r.map_ms},
        {"total", r.total_ms}}},
      {"map", mapSummaryJson(r.map)},
      {"tum_stamps",
       {{"reordered", r.stamping.reordered}, {"ties", r.stamping.ties}, {"invented", r.stamping.invented}}},
      {"log_duration_s", r.log_duration},
      {"real_time_factor", seconds > 0 ? r.log_duration / seconds : 0.0}};
}

}  // namespace

std::vector<std::string> trajectoryFormatNames() { return namesIn(kTrajectoryFormats); }
TrajectoryFormat parseTrajectoryFormat(const std::string& name) {
  return valueIn(kTrajectoryFormats, name, "trajectory format");
}
std::string trajectoryFormatName(TrajectoryFormat format) { return nameIn(kTrajectoryFormats, format, "?"); }

WarningHandler warningsOrStderr(const WarningHandler& handler) {
  if (handler) return handler;
  return
      [](const std::string& message) { std::fprintf(stderr, "landscape: warning: %s\n", message.c_str()); };
}

LogSlamResult LogSlamPipeline::run(const std::string& input, const std::string& out_folder) {
  const auto started = std::chrono::steady_clock::now();
  LogSlamParams p = params_;
  const WarningHandler warn = warningsOrStderr(p.warnings);
  resolveResolution(p.map, false);
  p.slam.filter = p.filter;
  // the map is built in a second pass over the log once the trajectory is final, so that no
  // scan is kept in memory: the log must be a file that can be read twice
  if (!std::filesystem::is_regular_file(input) && std::filesystem::exists(input))
    throw InputError(input, 0, "slam reads the log twice (trajectory, then map): give a file, not a pipe");
  auto reader = openLog(input, p.format, p.topics);
  if (p.warnings) reader->setWarningHandler(p.warnings);
  StagedFolder out(out_folder);
  std::ofstream labels(out.stagedPath("labels.csv"), std::ios::binary);
  if (!labels) throw OutputError(out.finalPath("labels.csv"), "cannot create");
  labels << "scan,beam,label\n";
  ScanStreamClassifier classifier(p.classifier, p.window);
  Slam2D slam(p.slam);
  Trajectory odometry;
  LogSlamResult r;
  Progress progress("slam: scan");
  RangeSurvey ranges;  // for an automatic max range
  auto on_scan = [&](const ClassifiedScan& c) {
    ranges.add(c.scan);
    for (std::size_t b = 0; b < c.beam_labels.size(); ++b)
      labels << c.scan.index << ',' << b << ',' << labelName(c.beam_labels[b]) << '\n';
    r.classify_ms += c.milliseconds;
    r.abstained_windows += c.window.abstained ? 1 : 0;
    for (Label l : c.beam_labels) {
      r.valid_beams += l != Label::Invalid;
      r.dynamic_beams += l == Label::Dynamic;
    }
    odometry.push_back({c.scan.timestamp, c.scan.odometry});
    if (!p.odometry_only) slam.add(c);
    progress.update(++r.scans);
  };
  if (!p.filter) {
    // every return static: no classification to run
    Scan scan;
    ClassifiedScan c;
    while (reader->next(scan)) {
      c.scan = scan;
      c.beam_labels.assign(scan.size(), Label::Invalid);
      for (std::size_t b = 0; b < scan.size(); ++b)
        if (scan.hasReturn(b)) c.beam_labels[b] = Label::Static;
      on_scan(c);
    }
  } else {
    classifyStream(*reader, classifier, on_scan);
  }
  progress.finish();
  labels.flush();
  if (!labels) throw OutputError(out.finalPath("labels.csv"), "write failed (disk full?)");
  labels.close();
  checkInterrupt();
  r.trajectory = p.odometry_only ? relativeToFirst(odometry) : slam.finish();
  const Trajectory tum = tumOrder(r.trajectory, p.scan_rate, &r.stamping, reader->stats().has_timestamps);
  writeTum(out.stagedPath("trajectory.tum"), tum);
  if (p.trajectory_format == TrajectoryFormat::Kitti)
    writeKittiPoses(out.stagedPath("trajectory.txt"), toTrajectory3(tum));
  warnAboutStamps(warn, input, r.stamping, p.scan_rate);
  // the occupancy map: every scan's static points at its optimised pose (second pass)
  const auto map_start = std::chrono::steady_clock::now();
  resolveMaxRange(p.map, &ranges);
  OccupancyMapBuilder builder(p.map.map);
  MapProducts products(p.map.map.resolution);
  auto second_pass = openLog(input, p.format, p.topics);
  second_pass->setWarningHandler([](const std::string&) {});  // said once already, by the first pass
  std::unique_ptr<LabelsReader> beam_labels;
  if (p.filter) beam_labels = std::make_unique<LabelsReader>(out.stagedPath("labels.csv"));
  insertLog(*second_pass, r.trajectory, out.finalPath("trajectory.tum"), beam_labels.get(), builder, products,
            "slam: map, scan");
  r.map = writeMapOutputs(out, builder, r.trajectory, products, p.map);
  r.map_ms = msSince(map_start);
  r.total_ms = msSince(started);
  r.slam = slam.summary();
  // the span of the stamps written: a log's own when usable, else the invented i / rate
  r.log_duration = tum.size() > 1 ? tum.back().t - tum.front().t : 0.0;
  r.summary_json = summaryJson(input, p, r).dump(2) + "\n";
  writeTextAtomic(out.stagedPath("summary.json"), r.summary_json);
  out.commit();
  return r;
}

}  // namespace landscape
