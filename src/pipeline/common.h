#pragma once
// Private to the pipelines: their JSON summaries (nlohmann-json stays out of the public headers)
// and their warnings.

#include <chrono>
#include <nlohmann/json.hpp>

#include "landscape/pipeline/map_products.h"

namespace landscape {

/// The "map" object of summary.json / map.json.
nlohmann::json mapSummaryJson(const MapOutputSummary& summary);
/// map.json's and summary.json's "lidar" object.
nlohmann::json beamsJson(const ChosenBeams& beams);

/// Milliseconds since `t0`.
inline double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// `handler`, or one that prints "landscape: warning: MESSAGE" on stderr.
WarningHandler warningsOrStderr(const WarningHandler& handler);

}  // namespace landscape
