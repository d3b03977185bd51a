// `landscape map LOG --trajectory TUM [--labels CSV] --out DIR`: an OctoMap occupancy map of a
// log from a given trajectory, with the dynamic beams of a labels file left out (to compare
// filters on identical poses).
#include <chrono>
#include <cstdio>
#include <memory>

#include "commands.h"
#include "landscape/error.h"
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

void runMap(MapCommandOptions& opt) {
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
  CLI::App* cmd = app.add_subcommand("map", "OctoMap occupancy map of a log from a given trajectory (and labels)");
  cmd->add_option("input", opt->input, "laser log (CMU, CARMEN, DP-SLAM)")->required();
  cmd->add_option("--trajectory", opt->trajectory, "TUM trajectory, one pose per scan (robot base)")->required();
  cmd->add_option("--labels", opt->labels, "labels CSV (scan,beam,label): dynamic beams are left out");
  cmd->add_option("--out", opt->out, "output folder")->required();
  addFormatOption(*cmd, opt->format);
  cmd->add_flag("--no-filter", opt->no_filter, "insert every return (ignore --labels)");
  addMapOptions(*cmd, opt->map);
  cmd->callback([opt] { runMap(*opt); });
}

}  // namespace landscape::cli
