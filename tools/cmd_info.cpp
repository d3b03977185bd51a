// `landscape info FILE`: what an input holds (format, scans, beams, ranges, path length).
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "core/atomic_output.h"
#include "landscape/io/frame_reader.h"
#include "landscape/io/scan_cloud.h"

namespace landscape::cli {
namespace {

struct InfoOptions {
  std::string input;
  Format format = Format::Auto;
  BagTopics topics;
  PointsFrame points_frame = PointsFrame::Auto;
  std::string json;  // "-" for stdout
};

/// Running min / mean / max.
struct Range {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  double sum = 0.0;
  std::size_t count = 0;
  void add(double v) {
    min = std::min(min, v);
    max = std::max(max, v);
    sum += v;
    ++count;
  }
  nlohmann::json toJson() const {
    if (count == 0) return nullptr;
    return {{"min", min}, {"mean", sum / static_cast<double>(count)}, {"max", max}};
  }
};

struct InfoSummary {
  std::size_t scans = 0;
  Range beams, range;
  std::size_t returns = 0, no_returns = 0;
  double first_time = 0.0, last_time = 0.0;
  double path_length = 0.0;
};

InfoSummary summarise(FrameReader& reader) {
  InfoSummary s;
  Frame frame;
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  Progress progress("info: frame", reader.knownFrameCount());
  while (reader.next(frame)) {
    if (s.scans == 0) s.first_time = frame.timestamp;
    s.last_time = frame.timestamp;
    s.beams.add(static_cast<double>(frame.beams));
    for (const auto& p : frame.cloud) s.range.add(std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z));
    s.returns += frame.cloud.size();
    s.no_returns += frame.beams - frame.cloud.size();
    // Odometry path: laser logs use the robot's odometry pose, clouds their sensor pose.
    const Eigen::Vector3d position =
        reader.log() ? Eigen::Vector3d(reader.lastScan().odometry.x, reader.lastScan().odometry.y, 0.0)
                     : sensorPose(frame.cloud).translation();
    if (s.scans > 0) s.path_length += (position - previous).norm();
    previous = position;
    ++s.scans;
    progress.update(s.scans);
  }
  progress.finish();
  return s;
}

nlohmann::json toJson(const InfoOptions& opt, const FrameReader& reader, const InfoSummary& s) {
  nlohmann::json j;
  j["file"] = opt.input;
  j["format"] = formatName(reader.format());
  j["scans"] = s.scans;
  j["beams_per_scan"] = s.beams.toJson();
  j["returns"] = s.returns;
  j["no_returns"] = s.no_returns;
  j["range_m"] = s.range.toJson();
  j["path_length_m"] = s.path_length;
  if (isSequence(reader.format())) j["points_frame"] = pointsFrameName(reader.pointsFrame());
  if (const LogReader* log = reader.log()) {
    const LogStats& st = log->stats();
    j["has_timestamps"] = st.has_timestamps;
    j["duration_s"] = st.has_timestamps ? s.last_time - s.first_time : 0.0;
    j["odometry_records"] = st.odometry_records;
    j["skipped_records"] = st.skipped_records;
    j["timestamp_regressions"] = st.timestamp_regressions;
    j["lines"] = st.lines;
    j["bytes"] = st.bytes;
    j["params"] = log->params();
  }
  return j;
}

void printTable(const nlohmann::json& j) {
  auto row = [](const std::string& key, const std::string& value) {
    std::cout << std::left << std::setw(22) << key << value << "\n";
  };
  auto stats = [](const nlohmann::json& r, int precision) {
    if (r.is_null()) return std::string("-");
    std::ostringstream os;
    os << std::fixed << std::setprecision(precision) << r["min"].get<double>() << " / "
       << std::setprecision(3) << r["mean"].get<double>() << " / " << std::setprecision(precision)
       << r["max"].get<double>();
    return os.str();
  };
  row("file", j["file"]);
  row("format", j["format"]);
  if (j.contains("points_frame")) row("points frame", j["points_frame"]);
  row("scans", std::to_string(j["scans"].get<std::size_t>()));
  row("beams min/mean/max", stats(j["beams_per_scan"], 0));
  row("returns", std::to_string(j["returns"].get<std::size_t>()) + " (" +
                     std::to_string(j["no_returns"].get<std::size_t>()) + " without return)");
  row("range m min/mean/max", stats(j["range_m"], 3));
  std::ostringstream path;
  path << std::fixed << std::setprecision(2) << j["path_length_m"].get<double>() << " m";
  row("odometry path", path.str());
  if (j.contains("duration_s")) {
    std::ostringstream d;
    d << std::fixed << std::setprecision(2) << j["duration_s"].get<double>() << " s";
    row("duration", j["has_timestamps"].get<bool>() ? d.str() : "no timestamps in this format");
    row("odometry records", std::to_string(j["odometry_records"].get<std::size_t>()));
    row("timestamp regressions", std::to_string(j["timestamp_regressions"].get<std::size_t>()));
  }
}

void runInfo(const InfoOptions& opt) {
  if (!opt.json.empty() && opt.json != "-") checkOutputPath(opt.json);  // before the work
  FrameReader reader(opt.input, opt.format, opt.topics, opt.points_frame);
  const InfoSummary s = summarise(reader);
  const nlohmann::json j = toJson(opt, reader, s);
  if (opt.json == "-") {
    std::cout << j.dump(2) << "\n";
    return;
  }
  printTable(j);
  if (!opt.json.empty()) writeTextAtomic(opt.json, j.dump(2) + "\n");
}

}  // namespace

void addInfoCommand(CLI::App& app) {
  auto opt = std::make_shared<InfoOptions>();
  CLI::App* cmd = app.add_subcommand("info", "print what a log, cloud or sequence holds");
  cmd->add_option("input", opt->input,
                  "laser log (CMU, CARMEN, DP-SLAM), cloud (PCD, PLY, CSV, KITTI) or 3D sequence folder "
                  "(DynamicMap, KITTI, clouds + trajectory.tum)")
      ->required();
  addLogOptions(*cmd, opt->format, opt->topics);
  addPointsFrameOption(*cmd, opt->points_frame);
  CLI::Option* json =
      cmd->add_option("--json", opt->json,
                      "print the summary as JSON instead of the table; with a file name, write it there too")
          ->expected(0, 1);
  cmd->callback([opt, json] {
    if (json->count() > 0 && opt->json.empty()) opt->json = "-";  // bare --json: JSON on stdout
    runInfo(*opt);
  });
}

}  // namespace landscape::cli
