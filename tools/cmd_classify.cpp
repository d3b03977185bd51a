// `landscape classify LOG --out labels.csv`: static / dynamic / invalid for every beam
// (LogClassifyPipeline).
#include <cstdio>

#include "commands.h"
#include "landscape/pipeline/log_classify.h"

namespace landscape::cli {
namespace {

struct ClassifyOptions {
  std::string input, out, json, png_dir;
  Format format = Format::Auto;
  BagTopics topics;
  std::size_t window = kDefaultWindow;
  bool online = false;
  std::string propensity = propensityName(ClassifierParams{}.propensity);
  std::string energy = energyName(ClassifierParams{}.energy);
  std::string solver = solverName(ClassifierParams{}.solver);
  std::vector<std::size_t> png_scans;
  std::size_t png_count = 6;
  ClassifierParams params;
};

void runClassify(const ClassifyOptions& opt) {
  LogClassifyParams p;
  p.format = opt.format;
  p.topics = opt.topics;
  p.window = opt.window;
  p.online = opt.online;
  p.classifier = opt.params;
  p.classifier.propensity = parsePropensity(opt.propensity);
  p.classifier.energy = parseEnergy(opt.energy);
  p.classifier.solver = parseSolver(opt.solver);
  p.png_folder = opt.png_dir;
  p.png_scans = opt.png_scans;
  p.png_count = opt.png_count;
  p.json = opt.json;
  const LogClassifyResult r = LogClassifyPipeline(p).run(opt.input, opt.out);
  std::printf(
      "classified %zu scans (%s + %s + %s, window %zu%s): dynamic %.2f %% of %zu valid beams\n", r.scans,
      opt.propensity.c_str(), opt.energy.c_str(), opt.solver.c_str(), opt.window, opt.online ? " online" : "",
      r.valid_beams ? 100.0 * static_cast<double>(r.dynamic_beams) / static_cast<double>(r.valid_beams) : 0.0,
      r.valid_beams);
  std::printf(
      "%.3f ms per scan (median %.3f), %zu unreliable windows, %zu abstained (fewer than %zu scans within "
      "%.2f m); labels in %s\n",
      r.mean_ms, r.median_ms, r.unreliable_scans.size(), r.abstained_windows, opt.params.min_window,
      opt.params.window_reach, opt.out.c_str());
}

}  // namespace

void addClassifyCommand(CLI::App& app) {
  auto opt = std::make_shared<ClassifyOptions>();
  ClassifierParams& p = opt->params;
  CLI::App* cmd = app.add_subcommand(
      "classify", "label every beam static, dynamic or invalid (landscape theory of aggregation)");
  cmd->add_option("input", opt->input, "laser log (CMU, CARMEN, DP-SLAM)")->required();
  cmd->add_option("--out", opt->out, "labels CSV (scan,beam,label)")->required();
  addLogOptions(*cmd, opt->format, opt->topics);
  cmd->add_option("--window", opt->window, "other scans in each window")->capture_default_str();
  cmd->add_flag("--online", opt->online, "window of earlier scans only (default: before and after)");
  cmd->add_option("--propensity", opt->propensity, "rigidity or hua2016")
      ->check(CLI::IsMember(propensityNames()))
      ->capture_default_str();
  cmd->add_option("--energy", opt->energy, "axelrod-bennett or eq12")
      ->check(CLI::IsMember(energyNames()))
      ->capture_default_str();
  cmd->add_option("--solver", opt->solver, "descent, spectral or exact")
      ->check(CLI::IsMember(solverNames()))
      ->capture_default_str();
  addWindowEvidenceOptions(*cmd, p);
  cmd->add_option("--gate", p.gate_radius, "correspondence gate radius, m")->capture_default_str();
  cmd->add_option("--consistency-floor", p.consistency_floor, "rigidity bound floor (range noise), m")
      ->capture_default_str();
  cmd->add_option("--angular-resolution", p.angular_resolution, "beam step for the wall-sliding bound, rad")
      ->capture_default_str();
  cmd->add_option("--odometry-translation", p.odometry_translation, "correspondence error per scan apart, m")
      ->capture_default_str();
  cmd->add_option("--odometry-rotation", p.odometry_rotation, "correspondence error per scan apart, rad")
      ->capture_default_str();
  cmd->add_option("--see-through-spread", p.see_through_spread,
                  "share of the per-scan correspondence error a seen-through place must clear sideways")
      ->capture_default_str();
  cmd->add_flag("!--no-align", p.align_window,
                "use the raw odometry between window scans (no ICP correction)");
  cmd->add_option("--margin", p.margin, "m beyond the bound at which a pair is fully inconsistent")
      ->capture_default_str();
  cmd->add_option("--delta-observation", p.delta_observation, "hua2016: observation noise in delta, m")
      ->capture_default_str();
  cmd->add_option("--delta-motion", p.delta_motion, "hua2016: motion noise in delta, m per sqrt(scan)")
      ->capture_default_str();
  cmd->add_option("--displacement-excess", p.displacement_excess,
                  "m beyond the slide bound that counts as moved")
      ->capture_default_str();
  cmd->add_option("--object-gap", p.object_gap, "m: points closer belong to one object cluster")
      ->capture_default_str();
  cmd->add_option("--object-extent", p.object_extent, "m: clusters at most this large move as one (0: off)")
      ->capture_default_str();
  cmd->add_option("--json", opt->json,
                  "write a run summary (dynamic fraction, unreliable windows, time per scan)");
  cmd->add_option("--png", opt->png_dir, "draw scans into this folder (static green, dynamic red)");
  cmd->add_option("--png-scans", opt->png_scans,
                  "scan indices to draw (default: the scans with most dynamic beams)")
      ->delimiter(',');
  cmd->add_option("--png-count", opt->png_count, "how many scans to draw by default")->capture_default_str();
  cmd->callback([opt] { runClassify(*opt); });
}

}  // namespace landscape::cli
