// The occupancy-map products of the pipelines (see map_products.h).
#include "landscape/pipeline/map_products.h"

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "core/atomic_output.h"
#include "landscape/core/error.h"
#include "landscape/core/labels.h"
#include "landscape/core/progress.h"
#include "landscape/io/lidar.h"
#include "landscape/viz/image.h"
#include "pipeline/common.h"

namespace landscape {

void resolveMaxRange(MapOutputParams& p, const RangeSurvey* survey) {
  if (p.max_range)
    p.map.max_range = *p.max_range;
  else
    p.map.max_range = survey ? survey->maxRange() : -1.0;
}

void resolveResolution(MapOutputParams& p, bool sequence) {
  if (p.resolution)
    p.map.resolution = *p.resolution;
  else
    p.map.resolution = sequence ? kSequenceMapResolution : MapParams{}.resolution;
}

ChosenBeams chooseBeams(const SequenceFilterParams& filter, const Cloud& first_frame) {
  ChosenBeams chosen{filter.sequence, ""};
  SequenceClassifierParams& p = chosen.params;
  if (filter.beams_given && filter.lidar != "auto")
    throw std::invalid_argument(
        "--lidar and --rings / --columns / --elevation-min / --elevation-max: give one");
  if (filter.beams_given) {
    chosen.source = "options";
  } else {
    const std::optional<LidarBeams> preset = lidarPreset(filter.lidar);
    if (filter.lidar != "auto" && !preset)
      throw std::invalid_argument("unknown LiDAR '" + filter.lidar + "'");
    const LidarBeams beams = filter.lidar == "auto" ? detectLidarBeams(first_frame) : *preset;
    p.rings = beams.rings;
    p.columns = beams.columns;
    p.elevation_min = beams.elevation_min;
    p.elevation_max = beams.elevation_max;
    chosen.source = beams.rings == 0         ? "none"
                    : filter.lidar == "auto" ? "detected"
                                             : "preset " + filter.lidar;
  }
  if (p.window == 0 || p.stride == 0 || !(p.node_voxel > 0.0) || !(p.ground_threshold >= 0.0) ||
      (p.rings > 0 && (p.columns == 0 || !(p.elevation_max > p.elevation_min))))
    throw std::invalid_argument(
        "--frame-window, --frame-stride and --node-voxel must be positive, --ground non-negative, and a "
        "range image needs --columns > 0 and --elevation-max above --elevation-min");
  return chosen;
}

std::string ChosenBeams::json() const { return beamsJson(*this).dump(); }

nlohmann::json beamsJson(const ChosenBeams& b) {
  const SequenceClassifierParams& p = b.params;
  return {{"source", b.source},
          {"rings", p.rings},
          {"columns", p.columns},
          {"elevation_min_deg", p.elevation_min * 180.0 / M_PI},
          {"elevation_max_deg", p.elevation_max * 180.0 / M_PI}};
}

nlohmann::json mapSummaryJson(const MapOutputSummary& s) {
  return {{"resolution_m", s.resolution},
          {"insertion", s.insertion},
          {"max_range_m", s.max_range},
          {"ray_voxel_m", s.ray_voxel},
          {"prob_hit", s.prob_hit},
          {"prob_miss", s.prob_miss},
          {"scans", s.scans},
          {"leaves", s.leaves},
          {"grid",
           {{"width", s.grid_width},
            {"height", s.grid_height},
            {"occupied_cells", s.occupied_cells},
            {"free_cells", s.free_cells}}},
          {"static_points", s.static_points},
          {"dynamic_points", s.dynamic_points},
          {"dynamic_returns", s.dynamic_returns},
          {"write_ms", s.write_ms}};
}

void MapProducts::insert(OccupancyMapBuilder& builder, const Scan& scan, const Pose2D& robot,
                         const std::vector<Label>* labels) {
  const auto dynamic = insertScan(builder, scan, robot, labels, &static_points);
  dynamic_returns += dynamic.size();
  for (const auto& p : dynamic) dynamic_points.add(p);
}

Cloud firstFrame(const std::string& input, Format format, PointsFrame points, const BagTopics& topics) {
  FrameReader reader(input, format, topics, points);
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

/// The header of an x y z PCD of `n` points whose data is `data` (ascii, binary).
std::string pcdHeader(std::size_t n, const char* data) {
  const std::string count = std::to_string(n);
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
         "COUNT 1 1 1\nWIDTH " +
         count + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + count + "\nDATA " + data + "\n";
}

}  // namespace

void writeMapPoints(const std::string& path, const std::string& shown_as, const VoxelPoints& points) {
  const std::vector<Eigen::Vector3f>& xyz = points.points();
  if (xyz.empty()) {  // PCL reads no binary cloud of 0 points
    writeTextAtomic(path, pcdHeader(0, "ascii"));
    return;
  }
  // the bytes pcl::io::savePCDFileBinary writes for a PointXYZ cloud (x y z, 12 bytes a point),
  // written from the points as they are: a copy into a pcl::PointCloud (16 bytes a point) was
  // the peak of a long 3D run (7M points at 600 frames of the hall)
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "x y z packed");
  const std::string header = pcdHeader(xyz.size(), "binary");
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) throw OutputError(shown_as, std::string("cannot write: ") + std::strerror(errno));
  const bool written = std::fwrite(header.data(), 1, header.size(), file) == header.size() &&
                       std::fwrite(xyz.data(), sizeof(Eigen::Vector3f), xyz.size(), file) == xyz.size();
  if (std::fclose(file) != 0 || !written) throw OutputError(shown_as, "write failed (disk full?)");
}

MapOutputSummary writeMapOutputs(StagedFolder& out, OccupancyMapBuilder& builder,
                                 const Trajectory& trajectory, const MapProducts& products,
                                 const MapOutputParams& options) {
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
  const double write_ms = msSince(t0);
  MapOutputSummary s;
  s.resolution = res;
  s.insertion = mapInsertionName(builder.settings().insertion);
  s.max_range = builder.settings().max_range;
  s.ray_voxel = builder.settings().ray_voxel;
  s.prob_hit = builder.settings().prob_hit;
  s.prob_miss = builder.settings().prob_miss;
  s.scans = builder.scans();
  s.leaves = tree.getNumLeafNodes();
  s.grid_width = grid.width;
  s.grid_height = grid.height;
  s.occupied_cells = occupied;
  s.free_cells = free;
  s.static_points = products.static_points.size();
  s.dynamic_points = products.dynamic_points.size();
  s.dynamic_returns = products.dynamic_returns;
  s.write_ms = write_ms;
  return s;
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
    insert_ms += msSince(t0);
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

}  // namespace landscape
