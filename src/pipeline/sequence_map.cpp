// A 3D OctoMap of a point sequence with dynamic-point removal (see sequence_map.h).
#include "landscape/pipeline/sequence_map.h"

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/atomic_output.h"
#include "core/name_table.h"
#include "core/spool.h"
#include "landscape/classifier/sequence_classifier.h"
#include "landscape/core/error.h"
#include "landscape/core/progress.h"
#include "landscape/viz/image.h"
#include "pipeline/common.h"

namespace landscape {
namespace {

const NameTable<Removal> kRemovals = {
    {Removal::OctoMap, "octomap"}, {Removal::Landscape, "landscape"}, {Removal::Combined, "combined"}};

/// The points of a frame in the map frame.
std::vector<Eigen::Vector3f> worldPoints(const Cloud& cloud) {
  const Eigen::Isometry3f T =
      Eigen::Translation3f(cloud.sensor_origin_.head<3>()) * cloud.sensor_orientation_;
  std::vector<Eigen::Vector3f> world;
  world.reserve(cloud.size());
  for (const auto& p : cloud) world.push_back(T * Eigen::Vector3f(p.x, p.y, p.z));
  return world;
}

}  // namespace

std::vector<std::string> removalNames() { return namesIn(kRemovals); }
Removal parseRemoval(const std::string& name) { return valueIn(kRemovals, name, "removal"); }
std::string removalName(Removal removal) { return nameIn(kRemovals, removal, "?"); }

SequenceMapResult SequenceMapPipeline::run(const std::string& input, const std::string& out_folder) {
  const auto started = std::chrono::steady_clock::now();
  SequenceMapParams opt = params_;
  const Format format = opt.format == Format::Auto ? detectFormat(input) : opt.format;
  if (!isSequenceInput(input, format, opt.topics))
    throw InputError(input, 0, "not a 3D sequence (" + formatName(format) + ")");
  resolveResolution(opt.map, true);
  if (opt.benchmark_output && format != Format::DynamicMap)
    throw std::invalid_argument("--benchmark-output is for a DynamicMap sequence (pcd/NNNNNN.pcd)");
  const std::string benchmark_path = (std::filesystem::path(input) / kBenchmarkOutput).string();
  if (opt.benchmark_output) checkOutputPath(benchmark_path);
  const bool classify = opt.removal != Removal::OctoMap;
  const ChosenBeams beams =
      chooseBeams(opt.sequence, firstFrame(input, format, opt.points_frame, opt.topics));
  const SequenceClassifierParams& sequence = beams.params;
  const bool ray_cast_removal = opt.removal != Removal::Landscape;
  if (opt.removal == Removal::Combined && !opt.prob_miss_given) opt.map.map.prob_miss = kCombinedProbMiss;
  FrameReader first_pass(input, format, opt.topics, opt.points_frame);
  StagedFolder out(out_folder);
  resolveMaxRange(opt.map, nullptr);
  OccupancyMapBuilder builder(opt.map.map);
  Progress progress("map: frame", first_pass.knownFrameCount());
  std::size_t frames = 0, points = 0, filter_dynamic = 0;
  double classify_ms = 0.0, insert_ms = 0.0;
  // the filter's decision on every point of every frame, for the second pass: on disk, 2 bits a
  // point (KITTI 00's 4541 frames of 124k points would hold 140 MB)
  enum Decision : std::uint8_t { kStatic, kDynamic, kGround };  // kStatic: the map decides
  CodeSpool decisions(out_folder);
  std::vector<std::uint8_t> d;
  // thinned: memory follows the mapped area, and the benchmark cannot tell (kMapPointsVoxel)
  const double thin = mapPointsVoxel(opt.map.map.resolution);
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
    insert_ms += msSince(t0);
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
      d.resize(c.labels.size());
      for (std::size_t i = 0; i < d.size(); ++i)
        d[i] = c.labels[i] == Label::Dynamic       ? kDynamic
               : c.evidence[i] == Evidence::Ground ? kGround
                                                   : kStatic;
      decisions.write(d);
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
    FrameReader second_pass(input, format, opt.topics, opt.points_frame);
    Progress keep_progress("map: keep, frame", frames);
    std::size_t done = 0;
    decisions.rewind();
    while (second_pass.next(frame)) {
      const std::vector<Eigen::Vector3f> world = worldPoints(frame.cloud);
      if (classify && (!decisions.read(d) || d.size() != world.size()))
        throw InputError(input, 0, "frame " + std::to_string(done) + " changed between the two passes");
      for (std::size_t i = 0; i < world.size(); ++i) {
        const Eigen::Vector3f& p = world[i];
        // the baseline: its own cell occupied
        const bool keep = classify ? keptByCombinedRemoval(tree, p, d[i] == kDynamic, d[i] == kGround)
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
    benchmark = std::make_unique<AtomicFile>(benchmark_path);
    writeMapPoints(benchmark->temporaryPath(), benchmark->path(), kept);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const std::size_t leaves = tree.getNumLeafNodes();  // a walk over the whole tree: once
  nlohmann::json summary = {{"input", input},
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
                            {"leaves", leaves},
                            {"classify_ms", classify_ms},
                            {"insert_ms", insert_ms},
                            {"total_ms", seconds * 1000.0}};
  if (classify) summary["lidar"] = beamsJson(beams);
  SequenceMapResult r;
  r.frames = frames;
  r.points = points;
  r.kept_points = kept_points;
  r.filter_dynamic_points = filter_dynamic;
  r.static_points = kept.size();
  r.removed_points_thinned = removed.size();
  r.leaves = leaves;
  r.classify_ms = classify_ms;
  r.insert_ms = insert_ms;
  r.total_ms = seconds * 1000.0;
  r.summary_json = summary.dump(2) + "\n";
  writeTextAtomic(out.stagedPath("map.json"), r.summary_json);
  out.commit();
  if (benchmark) benchmark->commit();
  return r;
}

}  // namespace landscape
