// `landscape classify LOG --out labels.csv`: static / dynamic / invalid for every beam.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>

#include "commands.h"
#include "landscape/atomic_output.h"
#include "landscape/error.h"
#include "landscape/image.h"
#include "landscape/log_reader.h"
#include "landscape/scan_classifier.h"

namespace landscape::cli {
namespace {

struct ClassifyOptions {
  std::string input, out, json, png_dir;
  Format format = Format::Auto;
  BagTopics topics;
  std::size_t window = kDefaultWindow;
  bool online = false;
  std::string propensity = "rigidity", energy = "axelrod-bennett", solver = "spectral";
  std::vector<std::size_t> png_scans;
  std::size_t png_count = 6;
  ClassifierParams params;
};

/// A scan kept for a picture.
struct Picture {
  std::size_t dynamic = 0;
  ClassifiedScan scan;
};

/// Keeps the `count` scans with the most dynamic beams, at least 10 scans apart.
void keepForPicture(std::vector<Picture>& pictures, const ClassifiedScan& s, std::size_t count) {
  const auto dynamic =
      static_cast<std::size_t>(std::count(s.beam_labels.begin(), s.beam_labels.end(), Label::Dynamic));
  if (dynamic == 0) return;
  for (auto& p : pictures) {
    if (s.scan.index < p.scan.scan.index + 10 && p.scan.scan.index < s.scan.index + 10) {
      if (dynamic > p.dynamic) p = {dynamic, s};
      return;
    }
  }
  pictures.push_back({dynamic, s});
  std::sort(pictures.begin(), pictures.end(),
            [](const Picture& a, const Picture& b) { return a.dynamic > b.dynamic; });
  if (pictures.size() > count) pictures.pop_back();
}

/// The scan around the robot, 16 m across, in the odometry frame: static green, dynamic red,
/// the robot blue with its heading (as the course project's figures).
void drawScan(const std::string& path, const ClassifiedScan& c) {
  constexpr int kSize = 800;
  constexpr double kMetres = 16.0, kScale = kSize / kMetres;
  Image image(kSize, kSize);
  const Pose2D& robot = c.scan.odometry;
  auto pixel = [&](double x, double y) {
    return Eigen::Vector2i(static_cast<int>(kSize / 2 + (x - robot.x) * kScale),
                           static_cast<int>(kSize / 2 - (y - robot.y) * kScale));
  };
  for (int m = -8; m <= 8; ++m) {  // 1 m grid
    const int v = static_cast<int>(kSize / 2 + m * kScale);
    image.line(v, 0, v, kSize - 1, {235, 235, 235});
    image.line(0, v, kSize - 1, v, {235, 235, 235});
  }
  for (std::size_t i = 0; i < c.scan.size(); ++i) {
    if (c.beam_labels[i] == Label::Invalid) continue;
    const Pose2D p = compose(c.scan.sensor, {c.scan.ranges[i] * std::cos(c.scan.angle(i)),
                                             c.scan.ranges[i] * std::sin(c.scan.angle(i)), 0.0});
    const auto q = pixel(p.x, p.y);
    image.disc(q.x(), q.y(), 3, c.beam_labels[i] == Label::Dynamic ? Rgb{220, 0, 0} : Rgb{0, 160, 0});
  }
  const auto r = pixel(robot.x, robot.y);
  image.disc(r.x(), r.y(), static_cast<int>(0.25 * kScale), {40, 80, 255});
  const auto h = pixel(robot.x + 0.6 * std::cos(robot.theta), robot.y + 0.6 * std::sin(robot.theta));
  image.line(r.x(), r.y(), h.x(), h.y(), {0, 0, 120}, 3);
  image.writePng(path);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

void runClassify(ClassifyOptions& opt) {
  opt.params.propensity = parsePropensity(opt.propensity);
  opt.params.energy = parseEnergy(opt.energy);
  opt.params.solver = parseSolver(opt.solver);
  if (opt.window == 0) throw std::invalid_argument("--window must be at least 1");
  auto reader = openLog(opt.input, opt.format, opt.topics);
  AtomicFile labels_file(opt.out);
  std::ofstream labels(labels_file.temporaryPath(), std::ios::binary);
  if (!labels) throw OutputError(opt.out, "cannot create");
  labels << "scan,beam,label\n";
  std::unique_ptr<StagedFolder> png;
  if (!opt.png_dir.empty()) png = std::make_unique<StagedFolder>(opt.png_dir);
  // every output is checked before the work (issue #21: a bad --json path failed at the end)
  std::unique_ptr<AtomicFile> json_file;
  if (!opt.json.empty()) json_file = std::make_unique<AtomicFile>(opt.json);

  ScanStreamClassifier classifier(opt.params, opt.window, opt.online);
  std::vector<Picture> pictures;
  std::vector<double> ms;
  std::vector<std::size_t> unreliable;
  std::size_t abstained = 0, abstained_beams = 0;
  std::size_t valid = 0, dynamic = 0, scans = 0;
  std::map<std::string, std::size_t> dynamic_by_evidence;
  std::array<std::size_t, 5> dynamic_by_range{}, valid_by_range{};  // 0-5, 5-10, 10-20, 20-40, 40+ m
  auto rangeBin = [](float r) { return r < 5 ? 0 : r < 10 ? 1 : r < 20 ? 2 : r < 40 ? 3 : 4; };
  Progress progress("classify: scan");
  classifyStream(*reader, classifier, [&](const ClassifiedScan& c) {
    for (std::size_t b = 0; b < c.beam_labels.size(); ++b) {
      labels << c.scan.index << ',' << b << ',' << labelName(c.beam_labels[b]) << '\n';
      valid += c.beam_labels[b] != Label::Invalid;
      dynamic += c.beam_labels[b] == Label::Dynamic;
    }
    for (std::size_t k = 0, b = 0; b < c.beam_labels.size(); ++b) {
      if (c.beam_labels[b] == Label::Invalid) continue;
      const int bin = rangeBin(c.scan.ranges[b]);
      ++valid_by_range[static_cast<std::size_t>(bin)];
      if (c.beam_labels[b] == Label::Dynamic) {
        ++dynamic_by_range[static_cast<std::size_t>(bin)];
        if (k < c.window.evidence.size()) ++dynamic_by_evidence[evidenceName(c.window.evidence[k])];
      }
      ++k;
    }
    if (c.window.abstained) {
      ++abstained;
      abstained_beams += c.window.labels.size();
    }
    ms.push_back(c.milliseconds);
    if (!c.window.reliable) unreliable.push_back(c.scan.index);
    if (png) {
      const bool chosen =
          std::find(opt.png_scans.begin(), opt.png_scans.end(), c.scan.index) != opt.png_scans.end();
      if (chosen)
        drawScan(png->stagedPath("scan_" + std::to_string(c.scan.index) + ".png"), c);
      else if (opt.png_scans.empty())
        keepForPicture(pictures, c, opt.png_count);
    }
    ++scans;
    progress.update(scans);
  });
  progress.finish();
  labels.flush();
  if (!labels) throw OutputError(opt.out, "write failed (disk full?)");
  labels.close();
  for (const auto& p : pictures)
    drawScan(png->stagedPath("scan_" + std::to_string(p.scan.scan.index) + ".png"), p.scan);

  const double mean_ms =
      ms.empty() ? 0.0 : std::accumulate(ms.begin(), ms.end(), 0.0) / static_cast<double>(ms.size());
  const nlohmann::json summary = {
      {"input", opt.input},
      {"scans", scans},
      {"valid_beams", valid},
      {"dynamic_beams", dynamic},
      {"dynamic_fraction", valid ? static_cast<double>(dynamic) / static_cast<double>(valid) : 0.0},
      {"dynamic_by_evidence", dynamic_by_evidence},
      {"dynamic_by_range",
       {{"bins_m", {"0-5", "5-10", "10-20", "20-40", "40+"}},
        {"dynamic", dynamic_by_range},
        {"valid", valid_by_range}}},
      {"abstained_windows", abstained},
      {"abstained_beams", abstained_beams},
      {"unreliable_windows", unreliable.size()},
      {"unreliable_scans", unreliable},
      {"ms_per_scan",
       {{"mean", mean_ms},
        {"median", median(ms)},
        {"max", ms.empty() ? 0.0 : *std::max_element(ms.begin(), ms.end())}}},
      {"parameters",
       {{"window", opt.window},
        {"online", opt.online},
        {"propensity", opt.propensity},
        {"energy", opt.energy},
        {"solver", opt.solver},
        {"gate_radius", opt.params.gate_radius},
        {"consistency_floor", opt.params.consistency_floor},
        {"angular_resolution", opt.params.angular_resolution},
        {"odometry_translation", opt.params.odometry_translation},
        {"odometry_rotation", opt.params.odometry_rotation},
        {"margin", opt.params.margin}}}};
  if (json_file) {
    writeTextTo(json_file->temporaryPath(), opt.json, summary.dump(2) + "\n");
    json_file->commit();
  }
  labels_file.commit();
  if (png) png->commit();
  std::printf("classified %zu scans (%s + %s + %s, window %zu%s): dynamic %.2f %% of %zu valid beams\n",
              scans, opt.propensity.c_str(), opt.energy.c_str(), opt.solver.c_str(), opt.window,
              opt.online ? " online" : "", 100.0 * summary["dynamic_fraction"].get<double>(), valid);
  std::printf(
      "%.3f ms per scan (median %.3f), %zu unreliable windows, %zu abstained (fewer than %zu scans within "
      "%.2f m); labels in %s\n",
      mean_ms, median(ms), unreliable.size(), abstained, opt.params.min_window, opt.params.window_reach,
      opt.out.c_str());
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
      ->check(CLI::IsMember({"rigidity", "hua2016"}))
      ->capture_default_str();
  cmd->add_option("--energy", opt->energy, "axelrod-bennett or eq12")
      ->check(CLI::IsMember({"axelrod-bennett", "eq12"}))
      ->capture_default_str();
  cmd->add_option("--solver", opt->solver, "descent, spectral or exact")
      ->check(CLI::IsMember({"descent", "spectral", "exact"}))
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
