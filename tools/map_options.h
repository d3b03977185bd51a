#pragma once
// The map and 3D-filter options that `landscape slam` and `landscape map` share, parsed into the
// pipelines' params (map_products.h).

#include <CLI/CLI.hpp>
#include <string>

#include "landscape/pipeline/map_products.h"

namespace landscape::cli {

/// \brief --resolution, --max-range (each "auto" or metres) and the other map options.
struct MapOutputOptions {
  MapOutputParams params;
  std::string resolution = "auto";  ///< auto: kSequenceMapResolution on a 3D sequence, MapParams' on a log
  std::string max_range = "auto";   ///< auto: RangeSurvey on a 2D log, no limit on a 3D sequence
  /// The params, with "auto" as none.
  MapOutputParams resolved() const;
};

/// Adds --resolution, --prob-hit, --prob-miss, --clamping-min/max, --max-range,
/// --clearing-range, --insertion, --ot, --no-png, --no-png-dynamic (defaults: OctoMap's).
void addMapOptions(CLI::App& command, MapOutputOptions& options);

/// \brief The 3D sequence options of `map` and `slam`: the filter's settings and the LiDAR's beams.
struct SequenceOptions {
  SequenceFilterParams filter;
  double elevation_min_deg = filter.sequence.elevation_min * 180.0 / M_PI;
  double elevation_max_deg = filter.sequence.elevation_max * 180.0 / M_PI;
  /// The params, the elevations in radians.
  SequenceFilterParams resolved() const;
};

/// Adds --frame-window, --node-voxel, --ground, --lidar, --rings, --columns, --elevation-min/max,
/// --align-window, --gate, --consistency-floor (prefixed "3D sequences:" in the help).
void addSequenceOptions(CLI::App& command, SequenceOptions& options);

}  // namespace landscape::cli
