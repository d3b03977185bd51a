#pragma once
/// \file sequence_map.h  A 3D OctoMap of a point sequence at its own poses, its dynamic points
/// removed by ray casting, by the landscape filter, or by both.

#include <string>
#include <vector>

#include "landscape/io/frame_reader.h"
#include "landscape/pipeline/map_products.h"

namespace landscape {

/// How a 3D sequence's dynamic points are removed:
///  - OctoMap: the benchmark's OctoMap baseline: every point of every frame is inserted, and kept
///    when its cell of the final map is occupied;
///  - Landscape: the LandscapeFilter on voxel nodes, each frame against its window; the static
///    points are kept (and inserted into the map);
///  - Combined: the filter's static points inserted; those off the ground plane are kept only
///    when their cell or one next to it ends occupied (keptByCombinedRemoval), the ground is kept.
enum class Removal { OctoMap, Landscape, Combined };
std::vector<std::string> removalNames();
Removal parseRemoval(const std::string& name);  ///< \throws std::invalid_argument
std::string removalName(Removal removal);

/// The file the KTH DynamicMap benchmark's scripts read a method's cleaned map from
/// (`<sequence>/<method>_output.pcd`, as DUFOMap writes dufomap_output.pcd).
constexpr const char* kBenchmarkOutput = "landscape_output.pcd";

struct SequenceMapParams {
  Format format = Format::Auto;
  BagTopics topics;  ///< a ROS 1 bag of PointCloud2: the cloud and odometry topics
  PointsFrame points_frame = PointsFrame::Auto;
  /// the best on the simulated scenes and on the real KITTI frames (docs/results-3d.md)
  Removal removal = Removal::Combined;
  /// Combined removal uses kCombinedProbMiss unless this is set (then map.map.prob_miss).
  bool prob_miss_given = false;
  bool benchmark_output = false;  ///< also <sequence>/landscape_output.pcd (DynamicMap only)
  SequenceFilterParams sequence;
  MapOutputParams map;
};

struct SequenceMapResult {
  std::size_t frames = 0, points = 0, kept_points = 0, filter_dynamic_points = 0;
  std::size_t static_points = 0, removed_points_thinned = 0, leaves = 0;
  double classify_ms = 0.0, insert_ms = 0.0, total_ms = 0.0;
  std::string summary_json;  ///< what map.json holds
};

/// \brief `landscape map SEQUENCE`: writes map.bt (+ map.ot), static_points.pcd (the kept points),
/// removed_points.pcd, map.png and map.json, all or nothing.
class SequenceMapPipeline {
 public:
  explicit SequenceMapPipeline(SequenceMapParams params) : params_(std::move(params)) {}
  SequenceMapResult run(const std::string& input, const std::string& out_folder);

 private:
  SequenceMapParams params_;
};

}  // namespace landscape
