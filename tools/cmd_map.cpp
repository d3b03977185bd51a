// `landscape map LOG --trajectory TUM [--labels CSV] --out DIR`: an OctoMap occupancy map of a
// log from a given trajectory, with the dynamic beams of a labels file left out (to compare
// filters on identical poses).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>

#include "commands.h"
#include "landscape/atomic_output.h"
#include "landscape/cloud_io.h"
#include "landscape/error.h"
#include "landscape/frame_reader.h"
#include "landscape/image.h"
#include "landscape/labels.h"
#include "landscape/log_reader.h"
#include "landscape/sequence_classifier.h"
#include "map_outputs.h"

namespace landscape::cli {
namespace {

/// How a 3D sequence's dynamic points are removed.
enum class Removal { OctoMap, Landscape, Combined };
const std::map<std::string, Removal> kRemovals = {
    {"octomap", Removal::OctoMap}, {"landscape", Removal::Landscape}, {"combined", Removal::Combined}};
std::string removalName(Removal r) {
  for (const auto& [name, value] : kRemovals)
    if (value == r) return name;
  return "?";
}

struct MapCommandOptions {
  std::string input, trajectory, labels, out;
  Format format = Format::Auto;
  BagTopics topics;
  PointsFrame points_frame = PointsFrame::Auto;
  bool no_filter = false;
  /// the best on the simulated scenes and on the real KITTI frames (docs/results-3d.md)
  Removal removal = Removal::Combined;
  SequenceOptions sequence;
  MapOutputOptions map;
  bool prob_miss_given = false;   // else --removal combined uses kCombinedProbMiss
  bool benchmark_output = false;  // also <sequence>/landscape_output.pcd
};

/// The file the KTH DynamicMap benchmark's scripts read a method's cleaned map from
/// (`<sequence>/<method>_output.pcd`, as DUFOMap writes dufomap_output.pcd).
constexpr const char* kBenchmarkOutput = "landscape_output.pcd";
std::string benchmarkOutputPath(const MapCommandOptions& opt) {
  return (std::filesystem::path(opt.input) / kBenchmarkOutput).string();
}

/// The points of a frame in the map frame.
std::vector<Eigen::Vector3f> worldPoints(const Cloud& cloud) {
  const Eigen::Isometry3f T =
      Eigen::Translation3f(cloud.sensor_origin_.head<3>()) * cloud.sensor_orientation_;
  std::vector<Eigen::Vector3f> world;
  world.reserve(cloud.size());
  for (const auto& p : cloud) world.push_back(T * Eigen::Vector3f(p.x, p.y, p.z));
  return world;
}

/// A 3D point sequence (DynamicMap, KITTI or cloud folder: FrameReader gives each frame its pose) into a
/// 3D OctoMap, with dynamic-point removal by
///  - octomap: the benchmark's OctoMap baseline: every point of every frame is inserted, and kept
///    when its cell of the final map is occupied;
///  - landscape: the LandscapeFilter on voxel nodes, each frame against its window; the static
///    points are kept (and inserted into the map);
///  - combined: the filter's static points inserted; those off the ground plane are kept only
///    when their cell or one next to it ends occupied (occupiedNear), the ground is kept.
void runSequenceMap(MapCommandOptions& opt, Format format) {
  const auto started = std::chrono::steady_clock::now();
  if (!opt.trajectory.empty() || !opt.labels.empty())
    throw CLI::ValidationError(
        "--trajectory and --labels are for laser logs; a point sequence carries its poses (VIEWPOINT)");
  if (opt.benchmark_output && format != Format::DynamicMap)
    throw CLI::ValidationError("--benchmark-output is for a DynamicMap sequence (pcd/NNNNNN.pcd)");
  if (opt.benchmark_output) checkOutputPath(benchmarkOutputPath(opt));
  const bool classify = opt.removal != Removal::OctoMap;
  const SequenceClassifierParams sequence =
      opt.sequence.params(firstFrame(opt.input, format, opt.points_frame));
  const bool ray_cast_removal = opt.removal != Removal::Landscape;
  if (opt.removal == Removal::Combined && !opt.prob_miss_given) opt.map.map.prob_miss = kCombinedProbMiss;
  FrameReader first_pass(opt.input, format, {}, opt.points_frame);
  StagedFolder out(opt.out);
  resolveMaxRange(opt.map, nullptr);
  OccupancyMapBuilder builder(opt.map.map);
  Progress progress("map: frame", first_pass.knownFrameCount());
  std::size_t frames = 0, points = 0, filter_dynamic = 0;
  double classify_ms = 0.0, insert_ms = 0.0;
  // the filter's decision on every point of every frame, 1 byte a point, for the second pass
  enum Decision : std::uint8_t { kStatic, kDynamic, kGround };  // kStatic: the map decides
  std::vector<std::vector<std::uint8_t>> decisions;
  // thinned to 1 cm: memory follows the mapped area, and the benchmark's 5 cm rule cannot tell
  const double thin = std::min(0.01, opt.map.map.resolution / 5.0);
  VoxelPoints kept(thin), removed(thin);
  std::size_t kept_points = 0;
  std::vector<Eigen::Vector3f> path;  // the sensor's, for map.png
  auto insert = [&](const Frame& frame, const std::vector<Label>* frame_labels) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<Eigen::Vector3f> world = worldPoints(frame.cloud);
    if (frame_labels) {
      std::size_t n = 0;
      for (std::size_t i = 0; i < world.size(); ++i) {
        if ((*frame_labels)[i] == Label::Static)
          world[n++] = world[i];
        else if (!ray_cast_removal)
          removed.add(world[i]);
      }
      filter_dynamic += world.size() - n;
      world.resize(n);
      if (!ray_cast_removal) {
        for (const auto& p : world) kept.add(p);
        kept_points += n;
      }
    }
    builder.insert(world, {}, frame.cloud.sensor_origin_.head<3>());
    path.push_back(frame.cloud.sensor_origin_.head<3>());
    insert_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    points += frame.cloud.size();
    progress.update(++frames);
  };
  Frame frame;
  if (classify) {
    FrameStreamClassifier classifier(sequence);
    classifyFrames(first_pass, classifier, [&](ClassifiedFrame& c) {
      classify_ms += c.milliseconds;
      insert(c.frame, &c.labels);
      if (!ray_cast_removal) return;
      std::vector<std::uint8_t> d(c.labels.size());
      for (std::size_t i = 0; i < d.size(); ++i)
        d[i] = c.labels[i] == Label::Dynamic       ? kDynamic
               : c.evidence[i] == Evidence::Ground ? kGround
                                                   : kStatic;
      decisions.push_back(std::move(d));
    });
  } else {
    while (first_pass.next(frame)) insert(frame, nullptr);
  }
  progress.finish();
  octomap::OcTree& tree = builder.tree();
  writeOctree(tree, out.stagedPath("map.bt"));
  if (opt.map.ot) writeOctree(tree, out.stagedPath("map.ot"));
  if (ray_cast_removal) {
    // second pass: keep the points whose cell ended occupied (the baseline) or, combined, as
    // keptByCombinedRemoval says (rays at grazing incidence erode a surface's cells, the
    // baseline's SA loss, but not the block around them)
    FrameReader second_pass(opt.input, format, {}, opt.points_frame);
    Progress keep_progress("map: keep, frame", frames);
    std::size_t done = 0;
    while (second_pass.next(frame)) {
      const std::vector<Eigen::Vector3f> world = worldPoints(frame.cloud);
      if (classify && (done >= decisions.size() || decisions[done].size() != world.size()))
        throw InputError(opt.input, 0, "frame " + std::to_string(done) + " changed between the two passes");
      for (std::size_t i = 0; i < world.size(); ++i) {
        const Eigen::Vector3f& p = world[i];
        // the baseline: its own cell occupied
        const bool keep = classify ? keptByCombinedRemoval(tree, p, decisions[done][i] == kDynamic,
                                                           decisions[done][i] == kGround)
                                   : occupiedNear(tree, p, 0);
        kept_points += keep ? 1 : 0;
        (keep ? kept : removed).add(p);
      }
      keep_progress.update(++done);
    }
    keep_progress.finish();
  }
  writeMapPoints(out.stagedPath("static_points.pcd"), out.finalPath("static_points.pcd"), kept);
  writeMapPoints(out.stagedPath("removed_points.pcd"), out.finalPath("removed_points.pcd"), removed);
  if (opt.map.png)
    topDownImage(kept.points(), opt.map.png_dynamic ? removed.points() : std::vector<Eigen::Vector3f>{}, path,
                 opt.map.map.resolution)
        .writePng(out.stagedPath("map.png"));
  std::unique_ptr<AtomicFile> benchmark;
  if (opt.benchmark_output) {
    benchmark = std::make_unique<AtomicFile>(benchmarkOutputPath(opt));
    writeMapPoints(benchmark->temporaryPath(), benchmark->path(), kept);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  nlohmann::json summary = {{"input", opt.input},
                            {"removal", removalName(opt.removal)},
                            {"frames", frames},
                            {"points", points},
                            {"kept_points", kept_points},
                            {"removed_points", points - kept_points},
                            {"filter_dynamic_points", filter_dynamic},
                            {"static_points", kept.size()},
                            {"removed_points_thinned", removed.size()},
                            {"resolution_m", tree.getResolution()},
                            {"ray_voxel_m", opt.map.map.ray_voxel},
                            {"prob_hit", opt.map.map.prob_hit},
                            {"prob_miss", opt.map.map.prob_miss},
                            {"leaves", tree.getNumLeafNodes()},
                            {"classify_ms", classify_ms},
                            {"insert_ms", insert_ms},
                            {"total_ms", seconds * 1000.0}};
  if (classify) summary["lidar"] = opt.sequence.beamsJson(sequence);
  writeTextAtomic(out.stagedPath("map.json"), summary.dump(2) + "\n");
  out.commit();
  if (benchmark) benchmark->commit();
  std::printf("map (%s): %zu frames, %zu points: %zu kept, %zu removed; %zu leaves at %.2f m in %.2f s\n",
              removalName(opt.removal).c_str(), frames, points, kept_points, points - kept_points,
              static_cast<std::size_t>(tree.getNumLeafNodes()), tree.getResolution(), seconds);
  std::printf("  per frame: classify %.1f ms, insert %.1f ms\n", frames ? classify_ms / frames : 0.0,
              frames ? insert_ms / frames : 0.0);
  std::printf("wrote %s/{map.bt,%s%sstatic_points.pcd,removed_points.pcd,map.json}%s\n", opt.out.c_str(),
              opt.map.ot ? "map.ot," : "", opt.map.png ? "map.png," : "",
              opt.benchmark_output ? (" and " + benchmarkOutputPath(opt)).c_str() : "");
}

void runMap(MapCommandOptions& opt) {
  const Format format = opt.format == Format::Auto ? detectFormat(opt.input) : opt.format;
  resolveResolution(opt.map, isSequence(format));
  if (!isSequence(format) && opt.points_frame != PointsFrame::Auto)
    throw CLI::ValidationError("--points-frame is for 3D sequences");
  if (isSequence(format)) return runSequenceMap(opt, format);
  if (opt.trajectory.empty())
    throw CLI::ValidationError("--trajectory is required for a laser log (one pose per scan)");
  const auto started = std::chrono::steady_clock::now();
  const Trajectory trajectory = readTum(opt.trajectory);
  auto log = openLog(opt.input, opt.format, opt.topics);
  std::unique_ptr<LabelsReader> labels;
  if (!opt.labels.empty() && !opt.no_filter) labels = std::make_unique<LabelsReader>(opt.labels);
  StagedFolder out(opt.out);  // created once every input has opened
  if (opt.map.max_range == kAuto) {
    // the max range from the log's own returns: a pass that only reads
    RangeSurvey survey;
    auto first = openLog(opt.input, opt.format, opt.topics);
    first->setWarningHandler([](const std::string&) {});  // the map's pass says them
    Scan scan;
    while (first->next(scan)) survey.add(scan);
    resolveMaxRange(opt.map, &survey);
  } else {
    resolveMaxRange(opt.map, nullptr);
  }
  OccupancyMapBuilder builder(opt.map.map);
  MapProducts products(opt.map.map.resolution);
  const double insert_ms =
      insertLog(*log, trajectory, opt.trajectory, labels.get(), builder, products, "map: scan");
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
  std::printf("map: %zu scans, %zu static and %zu dynamic points, %zu x %zu cells (%zu occupied) in %.2f s\n",
              n, products.static_points.size(), products.dynamic_points.size(),
              summary["grid"]["width"].get<std::size_t>(), summary["grid"]["height"].get<std::size_t>(),
              summary["grid"]["occupied_cells"].get<std::size_t>(), seconds);
  std::printf("wrote %s/{map.bt,%smap.pgm,map.yaml,%sstatic_points.pcd,map.json}\n", opt.out.c_str(),
              opt.map.ot ? "map.ot," : "", opt.map.png ? "map.png," : "");
}

}  // namespace

void addMapCommand(CLI::App& app) {
  auto opt = std::make_shared<MapCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "map",
      "OctoMap occupancy map of a log from a given trajectory (and labels), or of a 3D point sequence");
  cmd->add_option(
         "input", opt->input,
         "laser log (CMU, CARMEN, DP-SLAM, ROS 1 bag), or a 3D sequence folder: DynamicMap (pcd/NNNNNN.pcd, "
         "world-frame points, the LiDAR pose in VIEWPOINT), KITTI (velodyne/*.bin + poses.txt) or clouds "
         "(*.pcd, *.ply) + trajectory.tum")
      ->required();
  cmd->add_option("--trajectory", opt->trajectory,
                  "TUM trajectory, one pose per scan (robot base); laser logs only");
  cmd->add_option("--labels", opt->labels, "labels CSV (scan,beam,label): dynamic beams are left out");
  cmd->add_option("--out", opt->out, "output folder")->required();
  addLogOptions(*cmd, opt->format, opt->topics);
  addPointsFrameOption(*cmd, opt->points_frame);
  cmd->add_flag("--no-filter", opt->no_filter, "insert every return (ignore --labels)");
  cmd->add_option_function<std::string>(
         "--removal", [opt](const std::string& name) { opt->removal = kRemovals.at(name); },
         "3D sequences: dynamic-point removal by octomap (ray casting), landscape (the filter) or combined "
         "(both)")
      ->check(CLI::IsMember(kRemovals))
      ->default_str(removalName(opt->removal));
  cmd->add_flag("--benchmark-output", opt->benchmark_output,
                std::string("DynamicMap sequences: also write the kept points as <sequence>/") +
                    kBenchmarkOutput +
                    ", where the KTH DynamicMap benchmark's scripts look for a method's map");
  addSequenceOptions(*cmd, opt->sequence);
  addMapOptions(*cmd, opt->map);
  CLI::Option* prob_miss = cmd->get_option("--prob-miss");
  char combined[64];
  std::snprintf(combined, sizeof combined, " (--removal combined: %g)", kCombinedProbMiss);
  prob_miss->description(prob_miss->get_description() + combined);
  cmd->callback([opt, prob_miss] {
    opt->prob_miss_given = prob_miss->count() > 0;
    runMap(*opt);
  });
}

}  // namespace landscape::cli
