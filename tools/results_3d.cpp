// The landscape filter on the simulated 3D LiDAR scenes, per point against the simulator's own
// labels: precision, recall and IoU of the dynamic class, static accuracy, and where the errors
// are (by class and by range), with the time per frame. Prints Markdown.
//   build/bin/results_3d [--scene street|hall] [--frames N] [--rings N --columns N] [--node-voxel M]
//                        [--window N] [--ground M] [--no-image] [--map] [--seed N] ... (--help)
//   --map: also builds the "filter + OctoMap" map of `landscape map --removal combined` (0.1 m)
//   and scores it as `landscape eval dynamic-map` does, with the ground-truth voxels it loses
//   (static) or keeps (dynamic) by class and by the evidence that decided their first point.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "landscape/classifier/sequence_classifier.h"
#include "landscape/core/point_index.h"
#include "landscape/eval/evaluation.h"
#include "landscape/map/occupancy_map.h"
#include "landscape/pipeline/map_products.h"
#include "landscape/sim/simulation3d.h"

using namespace landscape;

namespace {

struct Counts {
  std::size_t tp = 0, fp = 0, fn = 0, tn = 0;
  void add(bool truth, bool said) {
    if (truth && said)
      ++tp;
    else if (!truth && said)
      ++fp;
    else if (truth)
      ++fn;
    else
      ++tn;
  }
};

const char* semanticName(sim3d::Semantic s) {
  switch (s) {
    case sim3d::Semantic::Road:
      return "road";
    case sim3d::Semantic::Building:
      return "building";
    case sim3d::Semantic::Pole:
      return "pole";
    case sim3d::Semantic::Car:
      return "parked car";
    case sim3d::Semantic::Person:
      return "standing person";
    case sim3d::Semantic::MovingCar:
      return "moving car";
    case sim3d::Semantic::MovingPerson:
      return "moving person";
  }
  return "?";
}

/// One point of the sequence for the map-level score: where it is, what it is, what decided it.
struct MapPoint {
  Eigen::Vector3f world;
  sim3d::Semantic semantic;
  Evidence evidence;
  bool dynamic;  // truth
  bool said_dynamic;
};

/// `landscape map --removal combined` on the classified points (0.1 m OctoMap, the filter's static
/// points inserted; those off the ground kept only near an occupied cell), scored against the
/// ground-truth voxels as `eval dynamic-map` does, with the errors by class and evidence.
void scoreCombinedMap(const std::vector<MapPoint>& points, OccupancyMapBuilder& builder) {
  octomap::OcTree& tree = builder.tree();
  VoxelPoints kept(mapPointsVoxel(0.1)), gt(0.1);  // as `map` at 0.1 m
  std::vector<std::size_t> gt_source;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const MapPoint& p = points[i];
    if (gt.add(p.world)) gt_source.push_back(i);
    if (keptByCombinedRemoval(tree, p.world, p.said_dynamic, p.evidence == Evidence::Ground))
      kept.add(p.world);
  }
  const IndexedScan index(kept.points(), Eigen::Isometry3d::Identity());
  std::map<std::string, std::size_t> lost_static, kept_dynamic;
  std::size_t n_static = 0, n_dynamic = 0, ok_static = 0, ok_dynamic = 0;
  for (std::size_t g = 0; g < gt.size(); ++g) {
    const MapPoint& p = points[gt_source[g]];
    const bool in_output = index.nearest(gt.points()[g], static_cast<float>(kDynamicMapDistance)) >= 0;
    const std::string key = std::string(semanticName(p.semantic)) + ", " + evidenceName(p.evidence) +
                            (p.said_dynamic ? ", said dynamic" : ", said static");
    if (p.dynamic) {
      ++n_dynamic;
      if (in_output)
        ++kept_dynamic[key];
      else
        ++ok_dynamic;
    } else {
      ++n_static;
      if (in_output)
        ++ok_static;
      else
        ++lost_static[key];
    }
  }
  const double sa = 100.0 * ok_static / std::max<std::size_t>(1, n_static),
               da = 100.0 * ok_dynamic / std::max<std::size_t>(1, n_dynamic);
  std::printf(
      "\nfilter + OctoMap map (0.1 m): SA %.2f, DA %.2f, AA %.2f over %zu static and %zu dynamic "
      "ground-truth voxels\n",
      sa, da, std::sqrt(sa * da), n_static, n_dynamic);
  std::printf(
      "\n| ground-truth voxels lost (static) / kept (dynamic), by their first point | voxels |\n|---|---|\n");
  for (const auto& [key, n] : lost_static) std::printf("| static lost: %s | %zu |\n", key.c_str(), n);
  for (const auto& [key, n] : kept_dynamic) std::printf("| dynamic kept: %s | %zu |\n", key.c_str(), n);
}

}  // namespace

int main(int argc, char** argv) {
  std::string scene = "street";
  int frames = 60;
  bool map = false;
  std::uint64_t seed = sim3d::SceneParams{}.seed;
  SequenceClassifierParams params;
  sim3d::LidarParams lidar;
  bool no_image = false;
  CLI::App app{"the landscape filter on the simulated 3D scenes, per point and (--map) as the combined map"};
  app.add_option("--scene", scene, "simulated scene")
      ->check(CLI::IsMember(sim3d::sceneNames()))
      ->capture_default_str();
  app.add_option("--frames", frames, "revolutions")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--seed", seed, "random seed")->capture_default_str();
  app.add_option("--node-voxel", params.node_voxel, "the filter's node voxel, m")->capture_default_str();
  app.add_option("--window", params.window, "other frames in each window")->capture_default_str();
  app.add_option("--stride", params.stride, "frames between two window frames")->capture_default_str();
  app.add_option("--floor", params.classifier.consistency_floor, "rigidity bound floor, m")
      ->capture_default_str();
  app.add_option("--gate", params.classifier.gate_radius, "correspondence gate radius, m")
      ->capture_default_str();
  app.add_option("--object-gap", params.classifier.object_gap, "m")->capture_default_str();
  app.add_option("--object-extent", params.classifier.object_extent, "m")->capture_default_str();
  app.add_option("--object-share", params.classifier.object_share)->capture_default_str();
  app.add_option("--ground", params.ground_threshold, "ground plane distance, m")->capture_default_str();
  app.add_option("--rings", lidar.rings, "the simulated LiDAR's rings")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  app.add_option("--columns", lidar.columns, "columns per revolution")
      ->check(CLI::Range(8, 8192))
      ->capture_default_str();
  app.add_flag("--no-image", no_image, "no range image (no free-space evidence)");
  app.add_flag("--map", map, "also the combined map's scores");
  app.add_flag("!--no-align", params.classifier.align_window, "no ICP alignment of the window");
  app.add_option("--odometry-translation", params.classifier.odometry_translation)->capture_default_str();
  app.add_option("--odometry-rotation", params.classifier.odometry_rotation)->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (no_image) params.rings = 0;
  sim3d::SceneParams settings = sim3d::namedScene(scene);
  settings.frames = frames;
  settings.seed = seed;
  settings.lidar = lidar;
  if (params.rings > 0) {
    params.rings = static_cast<std::size_t>(lidar.rings);
    params.columns = static_cast<std::size_t>(lidar.columns);
  }
  sim3d::LidarSimulator simulator(settings);
  FrameStreamClassifier classifier(params);
  // the simulator's labels of the frames waiting for their window
  std::map<std::size_t, sim3d::SimFrame> truth;
  Counts all;
  std::map<std::string, Counts> by_class;
  std::map<int, Counts> by_range;  // 10 m bins
  std::map<std::string, Counts> by_evidence;
  std::map<std::string, std::size_t> missed;  // moving points labelled static, by class and evidence
  double ms = 0.0;
  std::size_t done = 0, nodes = 0, unreliable = 0;
  std::vector<ClassifiedFrame> ready;
  MapParams map_settings;
  map_settings.resolution = 0.1;
  map_settings.prob_miss = kCombinedProbMiss;  // as `landscape map --removal combined`
  OccupancyMapBuilder builder(map_settings);
  std::vector<MapPoint> map_points;
  auto score = [&] {
    for (const auto& c : ready) {
      const sim3d::SimFrame& t = truth.at(c.frame.index);
      const Eigen::Isometry3f T = t.pose.cast<float>();
      std::vector<Eigen::Vector3f> hits;
      for (std::size_t i = 0; i < c.labels.size() && map; ++i) {
        const auto& p = t.cloud[i];
        const Eigen::Vector3f w = T * Eigen::Vector3f(p.x, p.y, p.z);
        map_points.push_back(
            {w, t.semantic[i], c.evidence[i], t.dynamic[i] != 0, c.labels[i] == Label::Dynamic});
        if (c.labels[i] == Label::Static) hits.push_back(w);
      }
      if (map) builder.insert(hits, {}, T.translation());
      for (std::size_t i = 0; i < c.labels.size(); ++i) {
        const bool said = c.labels[i] == Label::Dynamic;
        const bool dynamic = t.dynamic[i] != 0;
        all.add(dynamic, said);
        by_class[semanticName(t.semantic[i])].add(dynamic, said);
        by_evidence[std::string("evidence: ") + evidenceName(c.evidence[i])].add(dynamic, said);
        if (dynamic && !said)
          ++missed[std::string(semanticName(t.semantic[i])) + ", " + evidenceName(c.evidence[i])];
        const auto& p = t.cloud[i];
        by_range[static_cast<int>(std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z) / 10.0)].add(dynamic, said);
      }
      ms += c.milliseconds;
      nodes += c.window.nodes + c.window.partial + c.window.untracked;
      unreliable += c.window.reliable ? 0 : 1;
      truth.erase(c.frame.index);
      ++done;
    }
    ready.clear();
  };
  sim3d::SimFrame f;
  std::size_t index = 0;
  while (simulator.next(f)) {
    Frame frame;
    frame.index = index;
    frame.cloud = f.cloud;
    truth[index++] = f;
    classifier.push(std::move(frame), ready);
    score();
  }
  classifier.finish(ready);
  score();
  auto row = [](const char* name, const Counts& c) {
    const double precision = c.tp + c.fp ? 100.0 * c.tp / (c.tp + c.fp) : 0.0;
    const double recall = c.tp + c.fn ? 100.0 * c.tp / (c.tp + c.fn) : 0.0;
    const double iou = c.tp + c.fp + c.fn ? 100.0 * c.tp / (c.tp + c.fp + c.fn) : 0.0;
    const double static_accuracy = c.tn + c.fp ? 100.0 * c.tn / (c.tn + c.fp) : 0.0;
    std::printf("| %s | %zu | %zu | %.2f | %.2f | %.2f | %.2f |\n", name, c.tp + c.fn + c.fp + c.tn,
                c.tp + c.fn, precision, recall, iou, static_accuracy);
  };
  std::printf(
      "%s, %zu frames, node voxel %.2f m, window %zu: %.1f ms a frame, %.0f nodes a frame, %zu "
      "unreliable\n\n",
      scene.c_str(), done, params.node_voxel, params.window, ms / done, static_cast<double>(nodes) / done,
      unreliable);
  std::printf(
      "| points | count | dynamic | precision | recall | IoU | static accuracy "
      "|\n|---|---|---|---|---|---|---|\n");
  row("all", all);
  for (const auto& [name, c] : by_class) row(name.c_str(), c);
  for (const auto& [name, c] : by_evidence) row(name.c_str(), c);
  for (const auto& [bin, c] : by_range)
    row((std::to_string(bin * 10) + "-" + std::to_string(bin * 10 + 10) + " m").c_str(), c);
  std::printf(
      "\nMoving points labelled static, by class and evidence:\n\n| class, evidence | points |\n|---|---|\n");
  for (const auto& [name, n] : missed) std::printf("| %s | %zu |\n", name.c_str(), n);
  if (map) scoreCombinedMap(map_points, builder);
  return 0;
}
