#pragma once
// The occupancy-map products that `landscape slam` and `landscape map` write into their output
// folder, and the options that configure them (shared, so both commands read the same flags).

#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "landscape/atomic_output.h"
#include "landscape/occupancy_map.h"
#include "landscape/trajectory.h"

namespace landscape::cli {

struct MapOutputOptions {
  MapSettings map;
  bool ot = false;            ///< also write map.ot (full probabilities)
  bool png = true;            ///< map.png: the map, the trajectory and the removed dynamic points
  bool png_dynamic = true;
};

/// Adds --resolution, --prob-hit, --prob-miss, --clamping-min/max, --max-range,
/// --clearing-range, --insertion, --ot, --no-png, --no-png-dynamic (defaults: OctoMap's).
void addMapOptions(CLI::App& command, MapOutputOptions& options);

/// What a mapping run gathered besides the tree.
struct MapProducts {
  std::vector<Eigen::Vector3f> static_points;   ///< map frame
  std::vector<Eigen::Vector3f> dynamic_points;  ///< map frame, left out of the map

  /// One scan into `builder` at the robot pose (insertScan), its points gathered here.
  void insert(OccupancyMapBuilder& builder, const Scan& scan, const Pose2D& robot, const std::vector<Label>* labels) {
    const auto dynamic = insertScan(builder, scan, robot, labels, &static_points);
    dynamic_points.insert(dynamic_points.end(), dynamic.begin(), dynamic.end());
  }
};

/// Writes map.bt (+ map.ot), map.pgm + map.yaml (the 2D projection, map_server trinary),
/// map.png and static_points.pcd into `out`; returns their summary for summary.json.
nlohmann::json writeMapOutputs(StagedFolder& out, OccupancyMapBuilder& builder, const Trajectory& trajectory,
                               const MapProducts& products, const MapOutputOptions& options);

}  // namespace landscape::cli
