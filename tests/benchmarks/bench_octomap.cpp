// OctoMap insertion of a real log: OctoMap's plain insertPointCloud per scan, the same with lazy
// evaluation, and the project's batched insertion (the same leaves: tests/test_occupancy_map.cpp),
// at 5 cm and 10 cm. robotdata1.log at its odometry poses, every return, no-return beams
// clearing 4 m; and 3 simulated 64 x 2048 street frames (about 1.2e5 returns each, 3D rays of up
// to 80 m) at 10 cm. Counters: scans/s and points/s (returns + clearing rays).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "landscape/io/log_reader.h"
#include "landscape/map/occupancy_map.h"
#include "landscape/sim/simulation3d.h"

namespace {

std::string sharedData(const std::string& relative) {
  const char* env = std::getenv("LANDSCAPE_SHARED_DATA");
  return std::string(env ? env : LANDSCAPE_SHARED_DATA) + "/" + relative;
}

const std::vector<landscape::Scan>& scans() {
  static const std::vector<landscape::Scan> s = [] {
    std::vector<landscape::Scan> out;
    auto reader = landscape::openLog(sharedData("cmu16833/robotdata1.log"), landscape::Format::Auto);
    landscape::Scan scan;
    while (reader->next(scan)) out.push_back(scan);
    return out;
  }();
  return s;
}

void insertion(benchmark::State& state, landscape::MapInsertion mode) {
  landscape::MapParams settings;
  settings.insertion = mode;
  settings.resolution = static_cast<double>(state.range(0)) / 100.0;
  const auto& log = scans();
  std::size_t points = 0, leaves = 0;
  for (auto _ : state) {
    landscape::OccupancyMapBuilder builder(settings);
    for (const auto& s : log) landscape::insertScan(builder, s, s.odometry, nullptr);
    leaves = builder.tree().getNumLeafNodes();  // includes the final inner update and pruning
    points = builder.points();
  }
  state.counters["scans/s"] =
      benchmark::Counter(static_cast<double>(log.size()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["points/s"] =
      benchmark::Counter(static_cast<double>(points), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["leaves"] = static_cast<double>(leaves);
}

/// Simulated 64-ring frames: the returns in the map frame and the sensor origin.
struct Frame3D {
  std::vector<Eigen::Vector3f> hits;
  Eigen::Vector3f origin;
};
const std::vector<Frame3D>& frames3d() {
  static const std::vector<Frame3D> f = [] {
    landscape::sim3d::SceneParams scene = landscape::sim3d::namedScene("street");
    scene.frames = 3;
    scene.lidar.rings = 64;
    scene.lidar.columns = 2048;
    landscape::sim3d::LidarSimulator simulator(scene);
    landscape::sim3d::SimFrame frame;
    std::vector<Frame3D> out;
    while (simulator.next(frame)) {
      const Eigen::Affine3f pose = frame.pose.cast<float>();
      Frame3D f3{{}, pose.translation()};
      for (const auto& p : frame.cloud) f3.hits.push_back(pose * p.getVector3fMap());
      out.push_back(std::move(f3));
    }
    return out;
  }();
  return f;
}

void insertion3d(benchmark::State& state, landscape::MapInsertion mode) {
  landscape::MapParams settings;
  settings.insertion = mode;
  settings.resolution = 0.1;
  const auto& frames = frames3d();
  std::size_t points = 0, leaves = 0;
  for (auto _ : state) {
    landscape::OccupancyMapBuilder builder(settings);
    for (const auto& f : frames) builder.insert(f.hits, {}, f.origin);
    leaves = builder.tree().getNumLeafNodes();
    points = builder.points();
  }
  state.counters["scans/s"] =
      benchmark::Counter(static_cast<double>(frames.size()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["points/s"] =
      benchmark::Counter(static_cast<double>(points), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["leaves"] = static_cast<double>(leaves);
}

void BM_InsertPlain(benchmark::State& s) { insertion(s, landscape::MapInsertion::Plain); }
void BM_InsertLazy(benchmark::State& s) { insertion(s, landscape::MapInsertion::Lazy); }
void BM_InsertBatched(benchmark::State& s) { insertion(s, landscape::MapInsertion::Batched); }
void BM_Insert3DPlain(benchmark::State& s) { insertion3d(s, landscape::MapInsertion::Plain); }
void BM_Insert3DBatched(benchmark::State& s) { insertion3d(s, landscape::MapInsertion::Batched); }

}  // namespace

BENCHMARK(BM_InsertPlain)->Arg(5)->Arg(10)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_InsertLazy)->Arg(5)->Arg(10)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_InsertBatched)->Arg(5)->Arg(10)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Insert3DPlain)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Insert3DBatched)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_MAIN();
