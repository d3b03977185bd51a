// KD-tree choice for the correspondences: pcl::KdTreeFLANN against nanoflann (IndexedScan), exact
// 1-NN of every point of one scan in the next, on robotdata1.log scans (odometry frame).
//   build/bin/bench_kdtree --benchmark_repetitions=7 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdlib>
#include <vector>

#include "landscape/classifier/scan_classifier.h"
#include "landscape/io/log_reader.h"

namespace {
struct Pair {
  std::vector<Eigen::Vector3f> target, queries;
};

/// Consecutive scans of robotdata1.log in the odometry frame.
const std::vector<Pair>& pairs() {
  static std::vector<Pair> data = [] {
    const char* env = std::getenv("LANDSCAPE_SHARED_DATA");
    auto reader =
        landscape::openLog(std::string(env ? env : LANDSCAPE_SHARED_DATA) + "/cmu16833/robotdata1.log");
    std::vector<Pair> out;
    landscape::Scan scan;
    std::vector<Eigen::Vector3f> previous;
    while (reader->next(scan) && out.size() < 200) {
      auto index = landscape::indexScan(scan);
      if (!previous.empty()) out.push_back({previous, index->odometryPoints()});
      previous = index->odometryPoints();
    }
    return out;
  }();
  return data;
}

void pclKdTreeFlann(benchmark::State& state) {
  std::vector<pcl::PointCloud<pcl::PointXYZ>::Ptr> clouds;
  for (const auto& p : pairs()) {
    auto c = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    for (const auto& q : p.target) c->push_back({q.x(), q.y(), q.z()});
    clouds.push_back(c);
  }
  std::size_t queries = 0;
  std::vector<int> index(1);
  std::vector<float> distance(1);
  for (auto _ : state) {
    for (std::size_t k = 0; k < clouds.size(); ++k) {
      pcl::KdTreeFLANN<pcl::PointXYZ> tree;
      tree.setInputCloud(clouds[k]);
      for (const auto& q : pairs()[k].queries) {
        tree.nearestKSearch(pcl::PointXYZ(q.x(), q.y(), q.z()), 1, index, distance);
        ++queries;
      }
    }
    benchmark::DoNotOptimize(distance[0]);
  }
  state.counters["ns/query"] = benchmark::Counter(static_cast<double>(queries),
                                                  benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void nanoflannIndexedScan(benchmark::State& state) {
  std::size_t queries = 0;
  int sink = 0;
  for (auto _ : state) {
    for (const auto& p : pairs()) {
      landscape::IndexedScan tree(p.target, Eigen::Isometry3d::Identity());
      for (const auto& q : p.queries) {
        sink += tree.nearest(q, 1e9f);
        ++queries;
      }
    }
    benchmark::DoNotOptimize(sink);
  }
  state.counters["ns/query"] = benchmark::Counter(static_cast<double>(queries),
                                                  benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
}  // namespace

BENCHMARK(pclKdTreeFlann)->Unit(benchmark::kMillisecond);
BENCHMARK(nanoflannIndexedScan)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
