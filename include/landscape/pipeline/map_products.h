#pragma once
/// \file map_products.h  The occupancy-map products the pipelines write into their output folder
/// (map.bt, map.ot, map.pgm + map.yaml, map.png, static_points.pcd) and what configures them.

#include <Eigen/Core>
#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "landscape/classifier/sequence_classifier.h"
#include "landscape/core/labels.h"
#include "landscape/core/trajectory.h"
#include "landscape/io/log_reader.h"
#include "landscape/map/occupancy_map.h"

namespace landscape {

class StagedFolder;
class LabelsReader;

/// \brief The map of a run and its products.
struct MapOutputParams {
  MapParams map;  ///< map.resolution and map.max_range are set from the two below
  /// OctoMap leaf, m; none: kSequenceMapResolution on a 3D sequence, MapParams' on a 2D log.
  std::optional<double> resolution;
  /// Returns farther only clear space, m (< 0: no limit); none: RangeSurvey on a 2D log, no limit
  /// on a 3D sequence.
  std::optional<double> max_range;
  bool ot = false;          ///< also map.ot (full probabilities)
  bool png = true;          ///< map.png: the map, the trajectory and the removed dynamic points
  bool png_dynamic = true;  ///< the removed dynamic points in map.png
};

/// Sets params.map.resolution: params.resolution, else the default of a sequence or a 2D log.
void resolveResolution(MapOutputParams& params, bool sequence);
/// Sets params.map.max_range: params.max_range, else the survey's choice (none: no limit).
void resolveMaxRange(MapOutputParams& params, const RangeSurvey* survey);

/// \brief The 3D filter's settings and where its LiDAR beams come from.
struct SequenceFilterParams {
  SequenceClassifierParams sequence;
  /// "auto" (detectLidarBeams on the first frame), "none" or a preset (lidarNames()).
  std::string lidar = "auto";
  /// The beams of `sequence` (rings, columns, elevations) were given and decide; then lidar must
  /// be "auto".
  bool beams_given = false;
};

/// \brief The classifier settings a sequence runs with, its beams chosen.
struct ChosenBeams {
  SequenceClassifierParams params;
  std::string source;  ///< "detected", "preset NAME", "options" or "none" (the JSON's lidar.source)
  /// {"source", "rings", "columns", "elevation_min_deg", "elevation_max_deg"} as JSON text.
  std::string json() const;
};

/// The settings of `filter` with the LiDAR's beams from filter.lidar (detected on `first_frame`,
/// a frame of the sequence in its sensor frame) unless they were given.
/// \throws std::invalid_argument for inconsistent values.
ChosenBeams chooseBeams(const SequenceFilterParams& filter, const Cloud& first_frame);

/// The first frame of a sequence (for the LiDAR's detection). \throws InputError.
Cloud firstFrame(const std::string& input, Format format, PointsFrame points, const BagTopics& topics = {});

/// m: the voxel that thins a 3D map's point clouds (static_points.pcd, removed_points.pcd) to
/// one point each; at most the map's resolution / 2.5 (mapPointsVoxel). The benchmark's 5 cm rule cannot tell
/// it from 1 cm: on the simulated street and hall, seeds 1, 2, 3 and 7, SA is that of 1 cm within 0.01 and DA
/// within +0.06 (the OctoMap baseline, whose kept points are sparser: street SA -0.26, DA +0.31, AA the
/// same); on the three real KITTI 00 frames SA 98.89 both ways. The cloud then follows the mapped area: 600
/// frames of the hall keep 2.6M points (13.3M at 1 cm, 7.0M at 2 cm).
constexpr double kMapPointsVoxel = 0.04;
/// The thinning voxel of a 3D map of `resolution` (m): kMapPointsVoxel, or resolution / 2.5.
inline double mapPointsVoxel(double resolution) { return std::min(kMapPointsVoxel, resolution / 2.5); }

/// What a mapping run gathered besides the tree: one point per map voxel (the first to reach
/// it), so that memory grows with the mapped area, not with the log's length.
struct MapProducts {
  explicit MapProducts(double resolution) : static_points(resolution), dynamic_points(resolution) {}
  VoxelPoints static_points;        ///< map frame
  VoxelPoints dynamic_points;       ///< map frame, left out of the map
  std::size_t dynamic_returns = 0;  ///< every dynamic return, before thinning

  /// One scan into `builder` at the robot pose (insertScan), its points gathered here.
  void insert(OccupancyMapBuilder& builder, const Scan& scan, const Pose2D& robot,
              const std::vector<Label>* labels);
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

/// \brief What writeMapOutputs wrote, for the run summaries.
struct MapOutputSummary {
  double resolution = 0.0, max_range = 0.0, ray_voxel = 0.0, prob_hit = 0.0, prob_miss = 0.0;
  std::string insertion;
  std::size_t scans = 0, leaves = 0;
  int grid_width = 0, grid_height = 0;
  std::size_t occupied_cells = 0, free_cells = 0;
  std::size_t static_points = 0, dynamic_points = 0, dynamic_returns = 0;
  double write_ms = 0.0;
};

/// Writes map.bt (+ map.ot), map.pgm + map.yaml (the 2D projection, map_server trinary),
/// map.png and static_points.pcd of a 2D log into `out`.
MapOutputSummary writeMapOutputs(StagedFolder& out, OccupancyMapBuilder& builder,
                                 const Trajectory& trajectory, const MapProducts& products,
                                 const MapOutputParams& params);

}  // namespace landscape
