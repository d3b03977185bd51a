// Simulator speed: whole scenes of 1000 scans (the issue asks for under 5 s).
//   build/bin/bench_simulation --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "landscape/sim/simulation.h"

namespace {
void simulateScene(benchmark::State& state, const char* name) {
  landscape::sim::SceneParams config = landscape::sim::namedScene(name);
  config.scans = 1000;
  std::size_t scans = 0;
  for (auto _ : state) {
    landscape::sim::Simulator simulator(config);
    simulator.run([](const landscape::sim::OdometryRecord&) {},
                  [&](const landscape::sim::SimScan& s) {
                    benchmark::DoNotOptimize(s.ranges.data());
                    ++scans;
                  });
  }
  state.counters["scans/s"] = benchmark::Counter(static_cast<double>(scans), benchmark::Counter::kIsRate);
}
}  // namespace

BENCHMARK_CAPTURE(simulateScene, sparse, "sparse")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(simulateScene, crowd, "crowd")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(simulateScene, dominant_crowd, "dominant-crowd")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(simulateScene, loop, "loop")->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
