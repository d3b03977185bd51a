// `landscape map LOG --trajectory TUM [--labels CSV] --out DIR`: an OctoMap occupancy map of a
// log from a given trajectory, with the dynamic beams of a labels file left out (to compare
// filters on identical poses).
#include <chrono>
#include <cstdio>
#include <map>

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

/// The labels file as one vector per scan. \throws InputError for a row outside the log.
std::map<std::uint32_t, std::vector<Label>> labelsByScan(const std::string& path) {
  std::map<std::uint32_t, std::vector<Label>> out;
  for (const LabelRow& row : readLabels(path)) {
    auto& v = out[row.scan];
    if (v.size() <= row.beam) v.resize(row.beam + 1, Label::Invalid);
    v[row.beam] = row.label;
  }
  return out;
}

void runMap(MapCommandOptions& opt) {
  const auto started = std::chrono::steady_clock::now();
  const Trajectory trajectory = readTum(opt.trajectory);
  std::map<std::uint32_t, std::vector<Label>> labels;
  if (!opt.labels.empty() && !opt.no_filter) labels = labelsByScan(opt.labels);
  auto reader = openLog(opt.input, opt.format);
  StagedFolder out(opt.out);
  OccupancyMapBuilder builder(opt.map.map);
  MapProducts products;
  Progress progress("map: scan");
  Scan scan;
  std::size_t n = 0;
  double insert_ms = 0;
  while (reader->next(scan)) {
    if (n >= trajectory.size())
      throw InputError(opt.trajectory, trajectory.size(), "the trajectory has " + std::to_string(trajectory.size()) +
                                                              " poses but the log has more scans (one pose per scan)");
    const std::vector<Label>* scan_labels = nullptr;
    if (!labels.empty()) {
      const auto it = labels.find(static_cast<std::uint32_t>(n));
      if (it == labels.end() || it->second.size() != scan.size())
        throw InputError(opt.labels, 0, "no row for every beam of scan " + std::to_string(n) + " (" + std::to_string(scan.size()) + " beams)");
      scan_labels = &it->second;
    }
    const auto t0 = std::chrono::steady_clock::now();
    products.insert(builder, scan, trajectory[n].pose, scan_labels);
    insert_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    progress.update(++n);
  }
  progress.finish();
  if (n != trajectory.size())
    throw InputError(opt.trajectory, trajectory.size(), "the trajectory has " + std::to_string(trajectory.size()) +
                                                            " poses for a log of " + std::to_string(n) + " scans (one pose per scan)");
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
