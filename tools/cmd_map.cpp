// `landscape map LOG --trajectory TUM [--labels CSV] --out DIR`: an OctoMap occupancy map of a
// log from a given trajectory, with the dynamic beams of a labels file left out (to compare
// filters on identical poses; LogMapPipeline); or of a 3D sequence with its dynamic points
// removed (SequenceMapPipeline).
#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "landscape/pipeline/log_map.h"
#include "landscape/pipeline/sequence_map.h"
#include "map_options.h"

namespace landscape::cli {
namespace {

struct MapCommandOptions {
  std::string input, trajectory, labels, out;
  Format format = Format::Auto;
  BagTopics topics;
  PointsFrame points_frame = PointsFrame::Auto;
  bool no_filter = false;
  Removal removal = SequenceMapParams{}.removal;
  SequenceOptions sequence;
  MapOutputOptions map;
  bool prob_miss_given = false;   // else --removal combined uses kCombinedProbMiss
  bool benchmark_output = false;  // also <sequence>/landscape_output.pcd
};

void runSequenceMap(const MapCommandOptions& opt, Format format) {
  if (!opt.trajectory.empty() || !opt.labels.empty())
    throw CLI::ValidationError(
        "--trajectory and --labels are for laser logs; a point sequence carries its poses (VIEWPOINT)");
  if (opt.benchmark_output && format != Format::DynamicMap)
    throw CLI::ValidationError("--benchmark-output is for a DynamicMap sequence (pcd/NNNNNN.pcd)");
  SequenceMapParams p;
  p.format = format;
  p.topics = opt.topics;
  p.points_frame = opt.points_frame;
  p.removal = opt.removal;
  p.prob_miss_given = opt.prob_miss_given;
  p.benchmark_output = opt.benchmark_output;
  p.sequence = opt.sequence.resolved();
  p.map = opt.map.resolved();
  const SequenceMapResult r = SequenceMapPipeline(p).run(opt.input, opt.out);
  std::printf("map (%s): %zu frames, %zu points: %zu kept, %zu removed; %zu leaves at %.2f m in %.2f s\n",
              removalName(opt.removal).c_str(), r.frames, r.points, r.kept_points, r.points - r.kept_points,
              r.leaves, p.map.resolution.value_or(kSequenceMapResolution), r.total_ms / 1000.0);
  std::printf("  per frame: classify %.1f ms, insert %.1f ms\n", r.frames ? r.classify_ms / r.frames : 0.0,
              r.frames ? r.insert_ms / r.frames : 0.0);
  const std::string benchmark = (std::filesystem::path(opt.input) / kBenchmarkOutput).string();
  std::printf("wrote %s/{map.bt,%s%sstatic_points.pcd,removed_points.pcd,map.json}%s\n", opt.out.c_str(),
              p.map.ot ? "map.ot," : "", p.map.png ? "map.png," : "",
              opt.benchmark_output ? (" and " + benchmark).c_str() : "");
}

void runMap(const MapCommandOptions& opt) {
  const Format format = opt.format == Format::Auto ? detectFormat(opt.input) : opt.format;
  const bool sequence = isSequenceInput(opt.input, format, opt.topics);
  if (!sequence && opt.points_frame != PointsFrame::Auto)
    throw CLI::ValidationError("--points-frame is for 3D sequences");
  if (sequence) return runSequenceMap(opt, format);
  if (opt.trajectory.empty())
    throw CLI::ValidationError("--trajectory is required for a laser log (one pose per scan)");
  LogMapParams p;
  p.format = opt.format;
  p.topics = opt.topics;
  p.map = opt.map.resolved();
  const LogMapResult r =
      LogMapPipeline(p).run(opt.input, opt.trajectory, opt.no_filter ? std::string() : opt.labels, opt.out);
  std::printf("map: %zu scans, %zu static and %zu dynamic points, %d x %d cells (%zu occupied) in %.2f s\n",
              r.scans, r.map.static_points, r.map.dynamic_points, r.map.grid_width, r.map.grid_height,
              r.map.occupied_cells, r.total_ms / 1000.0);
  std::printf("wrote %s/{map.bt,%smap.pgm,map.yaml,%sstatic_points.pcd,map.json}\n", opt.out.c_str(),
              p.map.ot ? "map.ot," : "", p.map.png ? "map.png," : "");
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
         "--removal", [opt](const std::string& name) { opt->removal = parseRemoval(name); },
         "3D sequences: dynamic-point removal by octomap (ray casting), landscape (the filter) or combined "
         "(both)")
      ->check(CLI::IsMember(removalNames()))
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
