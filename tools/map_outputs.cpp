// Occupancy-map products of `landscape slam` and `landscape map` (see map_outputs.h).
#include "map_outputs.h"

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "commands.h"
#include "landscape/error.h"
#include "landscape/image.h"
#include "landscape/labels.h"
#include "landscape/lidar.h"
#include "landscape/log_reader.h"

namespace landscape::cli {

void addMapOptions(CLI::App& cmd, MapOutputOptions& o) {
  char leaf[96];
  std::snprintf(leaf, sizeof leaf, "auto: %g for 2D logs, %g for 3D sequences", MapSettings{}.resolution,
                kSequenceMapResolution);
  char bound[32];
  std::snprintf(bound, sizeof bound, "%g", kMaxMapResolution);
  const std::string maximum = bound;
  cmd.add_option("--resolution", o.resolution, "map: OctoMap leaf size, m (" + std::string(leaf) + ")")
      ->capture_default_str()
      ->check(autoOrNumber(kMinMapResolution, "m") & CLI::Validator(
                                                         [maximum](std::string& v) {
                                                           return v == kAuto || std::atof(v.c_str()) <=
                                                                                    kMaxMapResolution
                                                                      ? std::string()
                                                                      : "more than " + maximum + " m";
                                                         },
                                                         "AT MOST " + maximum));
  cmd.add_option("--prob-hit", o.map.prob_hit, "map: P(occupied) of a return")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 1.0));
  cmd.add_option("--prob-miss", o.map.prob_miss, "map: P(occupied) of a pass-through")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.5));
  cmd.add_option("--clamping-min", o.map.clamping_min, "map: lower probability clamp")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.5));
  cmd.add_option("--clamping-max", o.map.clamping_max, "map: upper probability clamp")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 1.0));
  char rule[160];
  std::snprintf(rule, sizeof rule,
                "auto: 2D logs the %g quantile of the returns' ranges, at most the sensor's; 3D no limit",
                kMaxRangeQuantile);
  cmd.add_option(
         "--max-range", o.max_range,
         "map: returns farther than this only clear space, m (< 0: no limit; " + std::string(rule) + ")")
      ->capture_default_str()
      ->check(autoOrNumber(-std::numeric_limits<double>::infinity(), "m"));
  cmd.add_option("--clearing-range", o.map.clearing_range,
                 "map: no-return beams clear space up to this, m (0: off)")
      ->capture_default_str();
  cmd.add_option_function<std::string>(
         "--insertion", [&o](const std::string& name) { o.map.insertion = parseMapInsertion(name); },
         "map: plain (insertPointCloud per scan), lazy, batched (same map, faster)")
      ->default_str(mapInsertionName(o.map.insertion));
  cmd.add_option("--ray-voxel", o.map.ray_voxel,
                 "map: one free-space ray per cube of this edge, m (0: every return; batched)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd.add_flag("--ot", o.ot, "also write map.ot (full probabilities)");
  cmd.add_flag("--no-png{false}", o.png, "do not draw map.png");
  cmd.add_flag("--no-png-dynamic{false}", o.png_dynamic, "leave the removed dynamic points out of map.png");
}

void resolveMaxRange(MapOutputOptions& o, const RangeSurvey* survey) {
  if (o.max_range != kAuto)
    o.map.max_range = std::strtod(o.max_range.c_str(), nullptr);
  else
    o.map.max_range = survey ? survey->maxRange() : -1.0;
}

void resolveResolution(MapOutputOptions& o, bool sequence) {
  if (o.resolution != kAuto)
    o.map.resolution = std::strtod(o.resolution.c_str(), nullptr);
  else
    o.map.resolution = sequence ? kSequenceMapResolution : MapSettings{}.resolution;
}

void addSequenceOptions(CLI::App& cmd, SequenceOptions& o) {
  SequenceClassifierParams& p = o.sequence;
  cmd.add_option("--frame-window", p.window, "3D sequences: other frames in each filter window")
      ->capture_default_str();
  cmd.add_option("--node-voxel", p.node_voxel, "3D sequences: the filter's node voxel, m")
      ->capture_default_str();
  cmd.add_option("--ground", p.ground_threshold, "3D sequences: ground plane distance, m (0: no ground)")
      ->capture_default_str();
  std::string presets;
  for (const auto& n : lidarNames())
    if (n != kAuto && n != "none") presets += (presets.empty() ? "" : ", ") + n;
  cmd.add_option("--lidar", o.lidar,
                 "3D sequences: the LiDAR, for the filter's range images: auto (read from the first frame: "
                 "rings, columns, elevations), none, or a preset: " +
                     presets)
      ->capture_default_str()
      ->check(CLI::IsMember(lidarNames()));
  const auto given = [&o](const std::string&) { o.beams_given = true; };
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

SequenceClassifierParams SequenceOptions::params(const Cloud& first_frame) const {
  SequenceClassifierParams p = sequence;
  if (beams_given && lidar != kAuto)
    throw CLI::ValidationError(
        "--lidar and --rings / --columns / --elevation-min / --elevation-max: give one");
  if (beams_given) {
    p.elevation_min = elevation_min_deg * M_PI / 180.0;
    p.elevation_max = elevation_max_deg * M_PI / 180.0;
    beams_source = "options";
  } else {
    const LidarBeams beams = lidar == kAuto ? detectLidarBeams(first_frame) : *lidarPreset(lidar);
    p.rings = beams.rings;
    p.columns = beams.columns;
    p.elevation_min = beams.elevation_min;
    p.elevation_max = beams.elevation_max;
    beams_source = beams.rings == 0 ? "none" : lidar == kAuto ? "detected" : "preset " + lidar;
  }
  if (p.window == 0 || !(p.node_voxel > 0.0) || !(p.ground_threshold >= 0.0) ||
      (p.rings > 0 && (p.columns == 0 || !(p.elevation_max > p.elevation_min))))
    throw CLI::ValidationError(
        "--frame-window and --node-voxel must be positive, --ground non-negative, and a range image "
        "needs --columns > 0 and --elevation-max above --elevation-min");
  return p;
}

nlohmann::json SequenceOptions::beamsJson(const SequenceClassifierParams& p) const {
  return {{"source", beams_source},
          {"rings", p.rings},
          {"columns", p.columns},
          {"elevation_min_deg", p.elevation_min * 180.0 / M_PI},
          {"elevation_max_deg", p.elevation_max * 180.0 / M_PI}};
}

Cloud firstFrame(const std::string& input, Format format, PointsFrame points) {
  FrameReader reader(input, format, {}, points);
  Frame frame;
  if (!reader.next(frame)) throw InputError(input, 0, "the sequence holds no frame");
  return std::move(frame.cloud);
}

namespace {

/// The projection as map_server trinary values: OctoMap's occupancy threshold decides
/// occupied (1) and free (0); cells no beam reached stay unknown.
OccupancyGrid trinary(const OccupancyGrid& projection, double threshold) {
  OccupancyGrid g = projection;
  for (float& v : g.cells)
    if (v >= 0.0f) v = v > threshold ? 1.0f : 0.0f;
  return g;
}

void drawMap(const std::string& path, const OccupancyGrid& grid, const Trajectory& trajectory,
             const std::vector<Eigen::Vector3f>* dynamic) {
  const int scale = std::max(1, std::min(4, 1200 / std::max(grid.width, grid.height)));
  MapCanvas canvas(grid, scale);
  if (dynamic)
    for (const auto& p : *dynamic) canvas.dot(p.head<2>().cast<double>(), 0, {220, 30, 30});
  std::vector<Eigen::Vector2d> path_points;
  for (const auto& s : trajectory) path_points.emplace_back(s.pose.x, s.pose.y);
  canvas.polyline(path_points, {30, 80, 220}, 2);
  if (!path_points.empty()) canvas.dot(path_points.front(), 4, {30, 170, 60});
  canvas.image().writePng(path);
}

}  // namespace

void writeMapPoints(const std::string& path, const std::string& shown_as, const VoxelPoints& points) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  cloud.reserve(points.size());
  for (const auto& p : points.points()) cloud.push_back({p.x(), p.y(), p.z()});
  cloud.width = static_cast<std::uint32_t>(cloud.size());
  cloud.height = 1;
  if (cloud.empty()) {  // PCL refuses to write an empty cloud
    writeTextAtomic(
        path,
        "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
        "COUNT 1 1 1\nWIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA ascii\n");
    return;
  }
  int status = -1;
  try {
    status = pcl::io::savePCDFileBinary(path, cloud);
  } catch (const std::exception& e) {  // PCL throws when the disk is full (raw_fallocate)
    throw OutputError(shown_as, std::string("write failed (disk full?): ") + e.what());
  }
  if (status != 0) throw OutputError(shown_as, "write failed (disk full?)");
}

nlohmann::json writeMapOutputs(StagedFolder& out, OccupancyMapBuilder& builder, const Trajectory& trajectory,
                               const MapProducts& products, const MapOutputOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  octomap::OcTree& tree = builder.tree();
  writeOctree(tree, out.stagedPath("map.bt"));
  if (options.ot) writeOctree(tree, out.stagedPath("map.ot"));
  // the 2D slice of the sensor plane (z = 0 for planar scans)
  const double res = tree.getResolution();
  const OccupancyGrid grid = trinary(projectTo2D(tree, -0.5 * res, 0.5 * res), tree.getOccupancyThres());
  const std::string pgm = out.stagedPath("map.pgm");
  out.stagedPath("map.yaml");
  writeMapServer(grid, pgm.substr(0, pgm.size() - 4));
  if (options.png)
    drawMap(out.stagedPath("map.png"), grid, trajectory,
            options.png_dynamic ? &products.dynamic_points.points() : nullptr);
  writeMapPoints(out.stagedPath("static_points.pcd"), out.finalPath("static_points.pcd"),
                 products.static_points);
  std::size_t occupied = 0, free = 0;
  for (float v : grid.cells) {
    if (v == 1.0f) ++occupied;
    if (v == 0.0f) ++free;
  }
  const double write_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return {
      {"resolution_m", res},
      {"insertion", mapInsertionName(builder.settings().insertion)},
      {"max_range_m", builder.settings().max_range},
      {"ray_voxel_m", builder.settings().ray_voxel},
      {"prob_hit", builder.settings().prob_hit},
      {"prob_miss", builder.settings().prob_miss},
      {"scans", builder.scans()},
      {"leaves", tree.getNumLeafNodes()},
      {"grid",
       {{"width", grid.width}, {"height", grid.height}, {"occupied_cells", occupied}, {"free_cells", free}}},
      {"static_points", products.static_points.size()},
      {"dynamic_points", products.dynamic_points.size()},
      {"dynamic_returns", products.dynamic_returns},
      {"write_ms", write_ms}};
}

double insertLog(LogReader& log, const Trajectory& trajectory, const std::string& trajectory_path,
                 LabelsReader* labels, OccupancyMapBuilder& builder, MapProducts& products,
                 const char* progress_label) {
  const std::string labels_path = labels ? labels->path() : std::string();
  Progress progress(progress_label, trajectory.size());
  Scan scan;
  std::vector<Label> scan_labels;
  std::uint32_t labelled_scan = 0;
  std::size_t n = 0;
  double insert_ms = 0;
  ScanPoses poses(trajectory);
  while (log.next(scan)) {
    checkPosesPerScan(trajectory_path, trajectory.size(), n + 1, false);
    const Pose2D* pose = poses.find(n, scan.timestamp);
    if (!pose)
      throw InputError(trajectory_path, 0,
                       "no pose for scan " + std::to_string(n) + " (each pose serves one scan)");
    if (labels && (!labels->next(labelled_scan, scan_labels) || labelled_scan != n ||
                   scan_labels.size() != scan.size()))
      throw InputError(labels_path, 0,
                       "no row for every beam of scan " + std::to_string(n) + " (" +
                           std::to_string(scan.size()) + " beams; rows list every scan in log order)");
    const auto t0 = std::chrono::steady_clock::now();
    products.insert(builder, scan, *pose, labels ? &scan_labels : nullptr);
    insert_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    progress.update(++n);
  }
  progress.finish();
  checkPosesPerScan(trajectory_path, trajectory.size(), n, true);
  if (labels && labels->next(labelled_scan, scan_labels))
    throw InputError(labels_path, 0,
                     "rows for scan " + std::to_string(labelled_scan) + " but the log has " +
                         std::to_string(n) + " scans");
  return insert_ms;
}

}  // namespace landscape::cli
