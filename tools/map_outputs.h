#pragma once
// The occupancy-map products that `landscape slam` and `landscape map` write into their output
// folder, and the options that configure them (shared, so both commands read the same flags).

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "landscape/atomic_output.h"
#include "landscape/frame_reader.h"
#include "landscape/labels.h"
#include "landscape/log_reader.h"
#include "landscape/occupancy_map.h"
#include "landscape/sequence_classifier.h"
#include "landscape/trajectory.h"

namespace landscape::cli {

struct MapOutputOptions {
  MapSettings map;
  /// --resolution as given: "auto" (2D logs: MapSettings' leaf; 3D sequences: kSequenceMapResolution) or
  /// metres.
  std::string resolution = "auto";
  /// --max-range as given: "auto" (2D logs: RangeSurvey; 3D sequences: no limit) or metres.
  std::string max_range = "auto";
  bool ot = false;  ///< also write map.ot (full probabilities)
  bool png = true;  ///< map.png: the map, the trajectory and the removed dynamic points
  bool png_dynamic = true;
};

/// Adds --resolution, --prob-hit, --prob-miss, --clamping-min/max, --max-range,
/// --clearing-range, --insertion, --ot, --no-png, --no-png-dynamic (defaults: OctoMap's).
void addMapOptions(CLI::App& command, MapOutputOptions& options);
/// Sets options.map.max_range from --max-range: the survey's choice for "auto" (none: no limit).
void resolveMaxRange(MapOutputOptions& options, const RangeSurvey* survey);
/// Sets options.map.resolution from --resolution: for "auto" kSequenceMapResolution on a 3D
/// sequence, else MapSettings' default.
void resolveResolution(MapOutputOptions& options, bool sequence);

/// \brief The 3D sequence options of `map` and `slam`: the filter's settings and the LiDAR's beams.
struct SequenceOptions {
  SequenceClassifierParams sequence;
  double elevation_min_deg = sequence.elevation_min * 180.0 / M_PI;
  double elevation_max_deg = sequence.elevation_max * 180.0 / M_PI;
  /// --lidar: "auto" (detectLidarBeams on the first frame), "none" or a preset (lidarNames()).
  std::string lidar = "auto";
  /// Whether --rings, --columns, --elevation-min or --elevation-max was given (then they decide).
  bool beams_given = false;
  /// Where the beams came from ("detected", "preset NAME", "options", "none"): the JSON's lidar.source.
  mutable std::string beams_source;
  /// The settings, in radians, the LiDAR's beams from --lidar (detected on `first_frame`, a frame
  /// of the sequence in its sensor frame) unless the beam options were given.
  /// \throws CLI::ValidationError for inconsistent values.
  SequenceClassifierParams params(const Cloud& first_frame) const;
  /// The beams the last params() chose, for map.json / summary.json.
  nlohmann::json beamsJson(const SequenceClassifierParams& params) const;
};

/// The first frame of a sequence (for the LiDAR's detection). \throws InputError.
Cloud firstFrame(const std::string& input, Format format, PointsFrame points);

/// Adds --frame-window, --node-voxel, --ground, --lidar, --rings, --columns, --elevation-min/max,
/// --align-window, --gate, --consistency-floor (prefixed "3D sequences:" in the help).
void addSequenceOptions(CLI::App& command, SequenceOptions& options);

/// What a mapping run gathered besides the tree: one point per map voxel (the first to reach
/// it), so that memory grows with the mapped area, not with the log's length.
struct MapProducts {
  explicit MapProducts(double resolution) : static_points(resolution), dynamic_points(resolution) {}
  VoxelPoints static_points;        ///< map frame
  VoxelPoints dynamic_points;       ///< map frame, left out of the map
  std::size_t dynamic_returns = 0;  ///< every dynamic return, before thinning

  /// One scan into `builder` at the robot pose (insertScan), its points gathered here.
  void insert(OccupancyMapBuilder& builder, const Scan& scan, const Pose2D& robot,
              const std::vector<Label>* labels) {
    const auto dynamic = insertScan(builder, scan, robot, labels, &static_points);
    dynamic_returns += dynamic.size();
    for (const auto& p : dynamic) dynamic_points.add(p);
  }
};

/// Streams `log` a scan at a time into `builder` at the poses of `trajectory` (one per scan, read
/// from `trajectory_path`), leaving out the dynamic beams of `labels` (every return is static
/// when it is null). Memory: one scan. Returns the milliseconds spent inserting.
/// \throws InputError when the trajectory or the labels do not have one entry per scan (beam).
double insertLog(LogReader& log, const Trajectory& trajectory, const std::string& trajectory_path,
                 LabelsReader* labels, OccupancyMapBuilder& builder, MapProducts& products,
                 const char* progress_label);

/// Writes `points` as a binary PCD (fields x y z; an empty cloud as a valid empty PCD) to the
/// staged path `path`; `shown_as` names it in errors. \throws OutputError.
void writeMapPoints(const std::string& path, const std::string& shown_as, const VoxelPoints& points);

/// Writes map.bt (+ map.ot), map.pgm + map.yaml (the 2D projection, map_server trinary),
/// map.png and static_points.pcd into `out`; returns their summary for summary.json.
nlohmann::json writeMapOutputs(StagedFolder& out, OccupancyMapBuilder& builder, const Trajectory& trajectory,
                               const MapProducts& products, const MapOutputOptions& options);

}  // namespace landscape::cli
