// The occupancy map of a 2D log from a given trajectory (see log_map.h).
#include "landscape/pipeline/log_map.h"

#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/atomic_output.h"
#include "landscape/core/labels.h"
#include "landscape/core/trajectory.h"
#include "pipeline/common.h"

namespace landscape {

LogMapResult LogMapPipeline::run(const std::string& input, const std::string& trajectory_path,
                                 const std::string& labels_path, const std::string& out_folder) {
  const auto started = std::chrono::steady_clock::now();
  LogMapParams p = params_;
  resolveResolution(p.map, false);
  const Trajectory trajectory = readTum(trajectory_path);
  auto log = openLog(input, p.format, p.topics);
  std::unique_ptr<LabelsReader> labels;
  if (!labels_path.empty()) labels = std::make_unique<LabelsReader>(labels_path);
  StagedFolder out(out_folder);  // created once every input has opened
  if (!p.map.max_range) {
    // the max range from the log's own returns: a pass that only reads
    RangeSurvey survey;
    auto first = openLog(input, p.format, p.topics);
    first->setWarningHandler([](const std::string&) {});  // the map's pass says them
    Scan scan;
    while (first->next(scan)) survey.add(scan);
    resolveMaxRange(p.map, &survey);
  } else {
    resolveMaxRange(p.map, nullptr);
  }
  OccupancyMapBuilder builder(p.map.map);
  MapProducts products(p.map.map.resolution);
  LogMapResult r;
  r.insert_ms = insertLog(*log, trajectory, trajectory_path, labels.get(), builder, products, "map: scan");
  r.scans = trajectory.size();
  r.map = writeMapOutputs(out, builder, trajectory, products, p.map);
  nlohmann::json summary = mapSummaryJson(r.map);
  summary["input"] = input;
  summary["trajectory"] = trajectory_path;
  summary["labels"] = labels_path;
  summary["filter"] = !labels_path.empty();
  summary["insert_ms"] = r.insert_ms;
  r.total_ms = msSince(started);
  summary["total_ms"] = r.total_ms;
  r.summary_json = summary.dump(2) + "\n";
  writeTextAtomic(out.stagedPath("map.json"), r.summary_json);
  out.commit();
  return r;
}

}  // namespace landscape
