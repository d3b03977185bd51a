// Every beam of a laser log labelled (see log_classify.h).
#include "landscape/pipeline/log_classify.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numeric>
#include <stdexcept>

#include "core/atomic_output.h"
#include "landscape/core/error.h"
#include "landscape/core/progress.h"
#include "landscape/viz/image.h"

namespace landscape {
namespace {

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

}  // namespace

LogClassifyResult LogClassifyPipeline::run(const std::string& input, const std::string& labels_csv) {
  const LogClassifyParams& opt = params_;
  if (opt.window == 0) throw std::invalid_argument("--window must be at least 1");
  auto reader = openLog(input, opt.format, opt.topics);
  AtomicFile labels_file(labels_csv);
  std::ofstream labels(labels_file.temporaryPath(), std::ios::binary);
  if (!labels) throw OutputError(labels_csv, "cannot create");
  labels << "scan,beam,label\n";
  std::unique_ptr<StagedFolder> png;
  if (!opt.png_folder.empty()) png = std::make_unique<StagedFolder>(opt.png_folder);
  // every output is checked before the work (issue #21: a bad --json path failed at the end)
  std::unique_ptr<AtomicFile> json_file;
  if (!opt.json.empty()) json_file = std::make_unique<AtomicFile>(opt.json);

  ScanStreamClassifier classifier(opt.classifier, opt.window, opt.online);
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
  if (!labels) throw OutputError(labels_csv, "write failed (disk full?)");
  labels.close();
  for (const auto& p : pictures)
    drawScan(png->stagedPath("scan_" + std::to_string(p.scan.scan.index) + ".png"), p.scan);

  const double mean_ms =
      ms.empty() ? 0.0 : std::accumulate(ms.begin(), ms.end(), 0.0) / static_cast<double>(ms.size());
  const nlohmann::json summary = {
      {"input", input},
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
        {"propensity", propensityName(opt.classifier.propensity)},
        {"energy", energyName(opt.classifier.energy)},
        {"solver", solverName(opt.classifier.solver)},
        {"gate_radius", opt.classifier.gate_radius},
        {"consistency_floor", opt.classifier.consistency_floor},
        {"angular_resolution", opt.classifier.angular_resolution},
        {"odometry_translation", opt.classifier.odometry_translation},
        {"odometry_rotation", opt.classifier.odometry_rotation},
        {"margin", opt.classifier.margin}}}};
  if (json_file) {
    writeTextTo(json_file->temporaryPath(), opt.json, summary.dump(2) + "\n");
    json_file->commit();
  }
  labels_file.commit();
  if (png) png->commit();
  LogClassifyResult r;
  r.scans = scans;
  r.valid_beams = valid;
  r.dynamic_beams = dynamic;
  r.abstained_windows = abstained;
  r.abstained_beams = abstained_beams;
  r.unreliable_scans = unreliable;
  r.dynamic_by_evidence = dynamic_by_evidence;
  r.mean_ms = mean_ms;
  r.median_ms = median(ms);
  r.max_ms = ms.empty() ? 0.0 : *std::max_element(ms.begin(), ms.end());
  r.summary_json = summary.dump(2) + "\n";
  return r;
}

}  // namespace landscape
