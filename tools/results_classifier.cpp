// The method table of METHOD.md section 6: every method on every named scene at three odometry
// noise levels, through the same CMU reader a user's log goes through. Prints Markdown.
//   build/bin/results_classifier [--scans N] [--wean-map wean.dat.gz]   (scripts/results writes
//   docs/results.md)
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "core/atomic_output.h"
#include "landscape/classifier/scan_classifier.h"
#include "landscape/eval/evaluation.h"
#include "landscape/io/cmu_writer.h"
#include "landscape/io/log_reader.h"
#include "landscape/sim/simulation.h"

using namespace landscape;

namespace {

struct Method {
  const char* name;
  Propensity propensity;
  Energy energy;
  Solver solver;
};

const Method kMethods[] = {
    {"hua2016 + Eq.12", Propensity::Hua2016, Energy::Eq12, Solver::Descent},
    {"hua2016 + Axelrod-Bennett", Propensity::Hua2016, Energy::AxelrodBennett, Solver::Descent},
    {"rigidity + descent", Propensity::Rigidity, Energy::AxelrodBennett, Solver::Descent},
    {"rigidity + spectral + descent", Propensity::Rigidity, Energy::AxelrodBennett, Solver::Spectral},
};

/// A simulated scene written as a CMU log (read back by the project's reader) and its labels.
struct Scene {
  std::string log_path;
  std::vector<Label> truth;  // scan * 180 + beam
};

Scene makeScene(const std::string& name, const std::string& noise, std::size_t scans, const std::string& dir,
                const std::string& wean_map) {
  sim::SceneParams c = sim::namedScene(name);
  c.scans = scans;
  c.odometry_noise = noise;
  c.wean_map = wean_map;
  sim::Simulator simulator(c);
  Scene scene;
  std::string log;
  simulator.run(
      [&](const sim::OdometryRecord& r) { appendCmuOdometry(log, r.odometry, r.t); },
      [&](const sim::SimScan& s) {
        appendCmuScan(log, s.odometry, compose(s.odometry, {sim::kLaserOffset, 0.0, 0.0}), s.ranges, s.t);
        scene.truth.insert(scene.truth.end(), s.labels.begin(), s.labels.end());
      });
  scene.log_path = dir + "/" + name + "-" + noise + ".log";
  writeTextAtomic(scene.log_path, log);
  return scene;
}

struct Row {
  LabelMetrics metrics;
  double ms_per_scan = 0;
  std::size_t unreliable = 0;
};

Row run(const Scene& scene, const Method& m) {
  ClassifierParams params;
  params.propensity = m.propensity;
  params.energy = m.energy;
  params.solver = m.solver;
  ScanStreamClassifier classifier(params, kDefaultWindow, false);
  auto reader = openLog(scene.log_path);
  Row row;
  double ms = 0;
  std::size_t scans = 0;
  classifyStream(*reader, classifier, [&](const ClassifiedScan& c) {
    for (std::size_t b = 0; b < c.beam_labels.size(); ++b) {
      const Label t = scene.truth[c.scan.index * 180 + b];
      if (t == Label::Invalid) continue;
      const bool pd = c.beam_labels[b] == Label::Dynamic, td = t == Label::Dynamic;
      auto& k = row.metrics;
      (pd && td ? k.true_positive : pd ? k.false_positive : td ? k.false_negative : k.true_negative)++;
    }
    ms += c.milliseconds;
    row.unreliable += !c.window.reliable;
    ++scans;
  });
  finishLabelMetrics(row.metrics);
  row.ms_per_scan = ms / static_cast<double>(std::max<std::size_t>(1, scans));
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t scans = 300;
  std::string wean_map;  // --wean-map PATH adds the scene in the real Wean Hall map
  CLI::App app{"the 2D classifier's methods on every simulated scene at three odometry-noise levels"};
  app.add_option("--scans", scans, "scans per scene")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--wean-map", wean_map, "wean.dat(.gz): adds the scene in the real Wean Hall map");
  CLI11_PARSE(app, argc, argv);
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("landscape-results-" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(dir);
  std::vector<std::string> scenes = {"sample", "sparse", "crowd",       "dominant-crowd",
                                     "slow",   "static", "stop-and-go", "loop"};
  if (!wean_map.empty()) scenes.push_back("wean");
  const std::vector<std::string> noises = {"good", "medium", "bad"};
  std::printf(
      "| scene | odometry | method | dynamic IoU | precision | recall | static acc. | dynamic rate | ms / "
      "scan |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& name : scenes) {
    for (const auto& noise : noises) {
      const Scene scene = makeScene(name, noise, scans, dir, wean_map);
      for (const auto& m : kMethods) {
        const Row r = run(scene, m);
        const auto& k = r.metrics;
        std::printf("| %s | %s | %s | %.3f | %.3f | %.3f | %.4f | %.4f | %.3f |\n", name.c_str(),
                    noise.c_str(), m.name, k.iou, k.precision, k.recall, k.static_accuracy,
                    k.predicted_dynamic_rate, r.ms_per_scan);
        std::fflush(stdout);
      }
    }
  }
  std::filesystem::remove_all(dir);
  return 0;
}
