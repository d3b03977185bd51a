// `landscape map LOG --trajectory TUM [--labels CSV] --out DIR`: an OctoMap occupancy map of a
// log from a given trajectory, with the dynamic beams of a labels file left out (to compare
// filters on identical poses).
#include <chrono>
#include <cstdio>
#include <memory>

#include "commands.h"
#include "landscape/cloud_io.h"
#include "landscape/error.h"
#include "landscape/frame_reader.h"
#include "landscape/labels.h"
#include "landscape/log_reader.h"
#include "map_outputs.h"

namespace landscape::cli {
namespace {

struct MapCommandOptions {
  std::string input, trajectory, labels, out;
  Format format = Format::Auto;
  bool no_filter = false;
  MapOutputOptions map;
};

/// A 3D point sequence (DynamicMap layout: pcd/NNNNNN.pcd, the sensor pose in VIEWPOINT) into a
/// 3D OctoMap, then the benchmark's OctoMap baseline of dynamic-point removal: every point of
/// every frame is kept when its cell of the final map is occupied, removed otherwise.
void runSequenceMap(MapCommandOptions& opt, Format format) {
  const auto started = std::chrono::steady_clock::now();
  if (!opt.trajectory.empty() || !opt.labels.empty())
    throw CLI::ValidationError("--trajectory and --labels are for laser logs; a point sequence carries its poses (VIEWPOINT)");
  FrameReader first_pass(opt.input, format);
  StagedFolder out(opt.out);
  OccupancyMapBuilder builder(opt.map.map);
  Progress progress("map: frame", first_pass.knownFrameCount());
  Frame frame;
  std::size_t frames = 0, points = 0;
  auto worldPoints = [](const Cloud& cloud) {
    const Eigen::Isometry3f T = Eigen::Translation3f(cloud.sensor_origin_.head<3>()) * cloud.sensor_orientation_;
    std::vector<Eigen::Vector3f> world;
    world.reserve(cloud.size());
    for (const auto& p : cloud) world.push_back(T * Eigen::Vector3f(p.x, p.y, p.z));
    return world;
  };
  while (first_pass.next(frame)) {
    builder.insert(worldPoints(frame.cloud), {}, frame.cloud.sensor_origin_.head<3>());
    points += frame.cloud.size();
    progress.update(++frames);
  }
  progress.finish();
  const double insert_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  octomap::OcTree& tree = builder.tree();
  writeOctree(tree, out.stagedPath("map.bt"));
  if (opt.map.ot) writeOctree(tree, out.stagedPath("map.ot"));
  // second pass: keep the points whose cell ended occupied (thinned to 1 cm: memory follows the
  // mapped area, and the benchmark's 5 cm rule cannot tell the difference)
  const double thin = std::min(0.01, opt.map.map.resolution / 5.0);
  VoxelPoints kept(thin), removed(thin);
  std::size_t kept_points = 0;
  FrameReader second_pass(opt.input, format);
  Progress keep_progress("map: keep, frame", frames);
  std::size_t done = 0;
  while (second_pass.next(frame)) {
    for (const auto& p : worldPoints(frame.cloud)) {
      const octomap::OcTreeNode* node = tree.search(p.x(), p.y(), p.z());
      const bool occupied = node && tree.isNodeOccupied(node);
      kept_points += occupied ? 1 : 0;
      (occupied ? kept : removed).add(p);
    }
    keep_progress.update(++done);
  }
  keep_progress.finish();
  writeMapPoints(out.stagedPath("static_points.pcd"), out.finalPath("static_points.pcd"), kept);
  writeMapPoints(out.stagedPath("removed_points.pcd"), out.finalPath("removed_points.pcd"), removed);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const nlohmann::json summary = {{"input", opt.input},
                                  {"frames", frames},
                                  {"points", points},
                                  {"kept_points", kept_points},
                                  {"removed_points", points - kept_points},
                                  {"static_points", kept.size()},
                                  {"removed_points_thinned", removed.size()},
                                  {"resolution_m", tree.getResolution()},
                                  {"leaves", tree.getNumLeafNodes()},
                                  {"insert_ms", insert_ms},
                                  {"total_ms", seconds * 1000.0}};
  writeTextAtomic(out.stagedPath("map.json"), summary.dump(2) + "\n");
  out.commit();
  std::printf("map: %zu frames, %zu points: %zu kept (occupied cells), %zu removed; %zu leaves at %.2f m in %.2f s\n", frames, points,
              kept_points, points - kept_points, static_cast<std::size_t>(tree.getNumLeafNodes()), tree.getResolution(), seconds);
  std::printf("wrote %s/{map.bt,%sstatic_points.pcd,removed_points.pcd,map.json}\n", opt.out.c_str(), opt.map.ot ? "map.ot," : "");
}

void runMap(MapCommandOptions& opt) {
  const Format format = opt.format == Format::Auto ? detectFormat(opt.input) : opt.format;
  if (format == Format::DynamicMap) return runSequenceMap(opt, format);
  if (opt.trajectory.empty()) throw CLI::ValidationError("--trajectory is required for a laser log (one pose per scan)");
  const auto started = std::chrono::steady_clock::now();
  const Trajectory trajectory = readTum(opt.trajectory);
  auto log = openLog(opt.input, opt.format);
  std::unique_ptr<LabelsReader> labels;
  if (!opt.labels.empty() && !opt.no_filter) labels = std::make_unique<LabelsReader>(opt.labels);
  StagedFolder out(opt.out);  // created once every input has opened
  OccupancyMapBuilder builder(opt.map.map);
  MapProducts products(opt.map.map.resolution);
  const double insert_ms = insertLog(*log, trajectory, opt.trajectory, labels.get(), builder, products, "map: scan");
  const std::size_t n = trajectory.size();
  nlohmann::json summary = writeMapOutputs(out, builder, trajectory, products, opt.map);
  summary["input"] = opt.input;
  summary["trajectory"] = opt.trajectory;
  summary["labels"] = opt.labels;
  summary["filter"] = !opt.no_filter && !opt.labels.empty();
  summary["insert_ms"] = insert_ms;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  summary["total_ms"] = seconds * 1000.0;
  writeTextAtomic(out.stagedPath("map.json"), summary.dump(2) + "\n");
  out.commit();
  std::printf("map: %zu scans, %zu static and %zu dynamic points, %zu x %zu cells (%zu occupied) in %.2f s\n", n,
              products.static_points.size(), products.dynamic_points.size(), summary["grid"]["width"].get<std::size_t>(),
              summary["grid"]["height"].get<std::size_t>(), summary["grid"]["occupied_cells"].get<std::size_t>(), seconds);
  std::printf("wrote %s/{map.bt,%smap.pgm,map.yaml,%sstatic_points.pcd,map.json}\n", opt.out.c_str(), opt.map.ot ? "map.ot," : "",
              opt.map.png ? "map.png," : "");
}

}  // namespace

void addMapCommand(CLI::App& app) {
  auto opt = std::make_shared<MapCommandOptions>();
  CLI::App* cmd = app.add_subcommand("map", "OctoMap occupancy map of a log from a given trajectory (and labels), or of a 3D point sequence");
  cmd->add_option("input", opt->input, "laser log (CMU, CARMEN, DP-SLAM), or a DynamicMap folder (pcd/NNNNNN.pcd, pose in VIEWPOINT)")->required();
  cmd->add_option("--trajectory", opt->trajectory, "TUM trajectory, one pose per scan (robot base); laser logs only");
  cmd->add_option("--labels", opt->labels, "labels CSV (scan,beam,label): dynamic beams are left out");
  cmd->add_option("--out", opt->out, "output folder")->required();
  addFormatOption(*cmd, opt->format);
  cmd->add_flag("--no-filter", opt->no_filter, "insert every return (ignore --labels)");
  addMapOptions(*cmd, opt->map);
  cmd->callback([opt] { runMap(*opt); });
}

}  // namespace landscape::cli
