// Reader throughput: MB/s of log text parsed into PCL clouds (robotdata2.log and intel).
//   build/bin/bench_readers --benchmark_repetitions=7 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "landscape/io/log_reader.h"
#include "landscape/io/scan_cloud.h"

namespace {
std::string dataPath(const char* relative) {
  const char* env = std::getenv("LANDSCAPE_SHARED_DATA");
  return std::string(env ? env : LANDSCAPE_SHARED_DATA) + "/" + relative;
}

/// Reads the whole log; with `to_cloud`, converts every scan into a cloud too.
void readLog(benchmark::State& state, const char* relative, bool to_cloud) {
  const std::string path = dataPath(relative);
  if (!std::filesystem::exists(path)) {
    state.SkipWithError(("missing " + path).c_str());
    return;
  }
  std::size_t bytes = 0, scans = 0;
  landscape::Scan scan;
  pcl::PointCloud<landscape::BeamPoint> cloud;
  for (auto _ : state) {
    auto reader = landscape::openLog(path);
    while (reader->next(scan)) {
      if (to_cloud) landscape::scanToCloud(scan, cloud);
      ++scans;
    }
    bytes += reader->stats().bytes;
    benchmark::DoNotOptimize(cloud.size());
  }
  state.SetBytesProcessed(static_cast<int64_t>(bytes));
  state.counters["scans/s"] = benchmark::Counter(static_cast<double>(scans), benchmark::Counter::kIsRate);
}
}  // namespace

BENCHMARK_CAPTURE(readLog, robotdata2_parse, "cmu16833/robotdata2.log", false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(readLog, robotdata2_to_clouds, "cmu16833/robotdata2.log", true)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(readLog, intel_gz_to_clouds, "carmen-corrected/intel-corrected.log.gz", true)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(readLog, loop5_to_clouds, "dpslam-loop5/loop5.log", true)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
