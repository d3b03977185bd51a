#pragma once
/// \file log_map.h  The occupancy map of a 2D laser log from a given trajectory, with the
/// dynamic beams of a labels file left out (to compare filters on identical poses).

#include <string>

#include "landscape/io/log_reader.h"
#include "landscape/pipeline/map_products.h"

namespace landscape {

struct LogMapParams {
  Format format = Format::Auto;
  BagTopics topics;
  MapOutputParams map;
};

struct LogMapResult {
  std::size_t scans = 0;
  MapOutputSummary map;
  double insert_ms = 0.0, total_ms = 0.0;
  std::string summary_json;  ///< what map.json holds
};

/// \brief `landscape map LOG --trajectory TUM [--labels CSV]`: writes map.bt (+ map.ot),
/// map.pgm + map.yaml, map.png, static_points.pcd and map.json, all or nothing.
class LogMapPipeline {
 public:
  explicit LogMapPipeline(LogMapParams params) : params_(std::move(params)) {}
  /// `trajectory`: a TUM file, one pose per scan; `labels`: a labels CSV, or empty (every return
  /// static). \throws InputError, OutputError.
  LogMapResult run(const std::string& input, const std::string& trajectory, const std::string& labels,
                   const std::string& out_folder);

 private:
  LogMapParams params_;
};

}  // namespace landscape
