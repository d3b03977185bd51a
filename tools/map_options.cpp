// The map and 3D-filter options of `landscape slam` and `landscape map` (see map_options.h).
#include "map_options.h"

#include <cmath>
#include <cstdlib>
#include <limits>

#include "commands.h"
#include "landscape/io/lidar.h"

namespace landscape::cli {

void addMapOptions(CLI::App& cmd, MapOutputOptions& options) {
  MapParams& map = options.params.map;
  char leaf[96];
  std::snprintf(leaf, sizeof leaf, "auto: %g for 2D logs, %g for 3D sequences", MapParams{}.resolution,
                kSequenceMapResolution);
  char bound[32];
  std::snprintf(bound, sizeof bound, "%g", kMaxMapResolution);
  const std::string maximum = bound;
  cmd.add_option("--resolution", options.resolution, "map: OctoMap leaf size, m (" + std::string(leaf) + ")")
      ->capture_default_str()
      ->check(autoOrNumber(kMinMapResolution, "m") & CLI::Validator(
                                                         [maximum](std::string& v) {
                                                           return v == kAuto || std::atof(v.c_str()) <=
                                                                                    kMaxMapResolution
                                                                      ? std::string()
                                                                      : "more than " + maximum + " m";
                                                         },
                                                         "AT MOST " + maximum));
  cmd.add_option("--prob-hit", map.prob_hit, "map: P(occupied) of a return")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 1.0));
  cmd.add_option("--prob-miss", map.prob_miss, "map: P(occupied) of a pass-through")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.5));
  cmd.add_option("--clamping-min", map.clamping_min, "map: lower probability clamp")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.5));
  cmd.add_option("--clamping-max", map.clamping_max, "map: upper probability clamp")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 1.0));
  char rule[160];
  std::snprintf(rule, sizeof rule,
                "auto: 2D logs the %g quantile of the returns' ranges, at most the sensor's; 3D no limit",
                kMaxRangeQuantile);
  cmd.add_option(
         "--max-range", options.max_range,
         "map: returns farther than this only clear space, m (< 0: no limit; " + std::string(rule) + ")")
      ->capture_default_str()
      ->check(autoOrNumber(-std::numeric_limits<double>::infinity(), "m"));
  cmd.add_option("--clearing-range", map.clearing_range,
                 "map: no-return beams clear space up to this, m (0: off)")
      ->capture_default_str();
  cmd.add_option_function<std::string>(
         "--insertion", [&map](const std::string& name) { map.insertion = parseMapInsertion(name); },
         "map: plain (insertPointCloud per scan), lazy, batched (same map, faster)")
      ->check(CLI::IsMember(mapInsertionNames()))
      ->default_str(mapInsertionName(map.insertion));
  cmd.add_option("--ray-voxel", map.ray_voxel,
                 "map: one free-space ray per cube of this edge, m (0: every return; batched)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd.add_flag("--ot", options.params.ot, "also write map.ot (full probabilities)");
  cmd.add_flag("--no-png{false}", options.params.png, "do not draw map.png");
  cmd.add_flag("--no-png-dynamic{false}", options.params.png_dynamic,
               "leave the removed dynamic points out of map.png");
}

MapOutputParams MapOutputOptions::resolved() const {
  MapOutputParams p = params;
  p.resolution.reset();
  p.max_range.reset();
  if (resolution != kAuto) p.resolution = std::strtod(resolution.c_str(), nullptr);
  if (max_range != kAuto) p.max_range = std::strtod(max_range.c_str(), nullptr);
  return p;
}

void addSequenceOptions(CLI::App& cmd, SequenceOptions& o) {
  SequenceClassifierParams& p = o.filter.sequence;
  cmd.add_option("--frame-window", p.window, "3D sequences: other frames in each filter window")
      ->capture_default_str();
  cmd.add_option("--frame-stride", p.stride,
                 "3D sequences: frames between two window frames (the window spans stride x "
                 "--frame-window frames)")
      ->capture_default_str();
  cmd.add_option("--node-voxel", p.node_voxel, "3D sequences: the filter's node voxel, m")
      ->capture_default_str();
  cmd.add_option("--ground", p.ground_threshold, "3D sequences: ground plane distance, m (0: no ground)")
      ->capture_default_str();
  std::string presets;
  for (const auto& n : lidarNames())
    if (n != kAuto && n != "none") presets += (presets.empty() ? "" : ", ") + n;
  cmd.add_option("--lidar", o.filter.lidar,
                 "3D sequences: the LiDAR, for the filter's range images: auto (read from the first frame: "
                 "rings, columns, elevations), none, or a preset: " +
                     presets)
      ->capture_default_str()
      ->check(CLI::IsMember(lidarNames()));
  const auto given = [&o](const std::string&) { o.filter.beams_given = true; };
  cmd.add_option("--rings", p.rings,
                 "3D sequences: the LiDAR's rings (0: no range image; instead of --lidar)")
      ->each(given);
  cmd.add_option("--columns", p.columns,
                 "3D sequences: the LiDAR's columns per revolution (instead of --lidar)")
      ->each(given);
  cmd.add_option("--elevation-min", o.elevation_min_deg,
                 "3D sequences: the lowest ring's elevation, deg (instead of --lidar)")
      ->each(given);
  cmd.add_option("--elevation-max", o.elevation_max_deg,
                 "3D sequences: the highest ring's elevation, deg (instead of --lidar)")
      ->each(given);
  cmd.add_flag("--align-window", p.classifier.align_window,
               "3D sequences: correct each window frame's pose by trimmed ICP (poses from odometry)");
  cmd.add_option("--gate", p.classifier.gate_radius, "3D sequences: correspondence gate radius, m")
      ->capture_default_str();
  cmd.add_option("--consistency-floor", p.classifier.consistency_floor,
                 "3D sequences: rigidity bound floor, m")
      ->capture_default_str();
}

SequenceFilterParams SequenceOptions::resolved() const {
  SequenceFilterParams p = filter;
  if (p.beams_given) {
    p.sequence.elevation_min = elevation_min_deg * M_PI / 180.0;
    p.sequence.elevation_max = elevation_max_deg * M_PI / 180.0;
  }
  return p;
}

}  // namespace landscape::cli
