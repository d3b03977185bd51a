// Classifier speed (one thread):
//  - per 180-beam scan of robotdata1.log, window 10 and the default 20, through the streaming
//    classifier (KD-trees, tracks, graph, solve, labels);
//  - growth with the number of points in a window (1e3 .. 1e5, dense then sparse graph);
//  - the course project's Ceres relaxation (continuous u_i in [0,1], pair residuals and a
//    penalty pushing u_i to 0 or 1) against the landscape solver on the same window graphs.
//   build/bin/bench_classifier --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <ceres/ceres.h>

#include <cmath>
#include <cstdlib>
#include <random>

#include "landscape/classifier/scan_classifier.h"
#include "landscape/io/log_reader.h"

using namespace landscape;

namespace {
std::string dataPath(const char* relative) {
  const char* env = std::getenv("LANDSCAPE_SHARED_DATA");
  return std::string(env ? env : LANDSCAPE_SHARED_DATA) + "/" + relative;
}

std::vector<Scan> firstScans(std::size_t n) {
  auto reader = openLog(dataPath("cmu16833/robotdata1.log"));
  std::vector<Scan> scans;
  Scan s;
  while (scans.size() < n && reader->next(s)) scans.push_back(s);
  return scans;
}

void perScan(benchmark::State& state) {
  const auto scans = firstScans(200);
  std::size_t classified = 0;
  for (auto _ : state) {
    ScanStreamClassifier c(ClassifierParams{}, static_cast<std::size_t>(state.range(0)));
    std::vector<ClassifiedScan> ready;
    for (const auto& s : scans) {
      c.push(s, ready);
      classified += ready.size();
      ready.clear();
    }
    c.finish(ready);
    classified += ready.size();
  }
  // seconds per scan (the table prints SI prefixes: 1.4m = 1.4 ms)
  state.counters["per_scan"] = benchmark::Counter(static_cast<double>(classified),
                                                  benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(perScan)->Arg(10)->Arg(20)->Unit(benchmark::kMillisecond);

/// A synthetic window: walls of a 20 m x 12 m room plus 30 walkers, sampled by `per_scan` points
/// in each of 11 scans along a 1 m path.
std::vector<std::unique_ptr<IndexedScan>> syntheticWindow(std::size_t per_scan) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<std::unique_ptr<IndexedScan>> scans;
  for (int s = 0; s <= 10; ++s) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = Eigen::Vector3d(0.1 * s, 0.0, 0.0);
    std::vector<Eigen::Vector3f> pts;
    for (std::size_t i = 0; i < per_scan; ++i) {
      Eigen::Vector3f w;
      if (i % 10 == 0) {  // a walker (10 % of the points)
        const int who = static_cast<int>(i / 10 % 30);
        w = Eigen::Vector3f(-8.0f + 0.5f * who + 0.2f * s, -4.0f + 0.25f * who, 0.0f) +
            0.1f * Eigen::Vector3f(u(rng) - 0.5f, u(rng) - 0.5f, 0.0f);
      } else {
        const float t = u(rng);
        switch (i % 4) {
          case 0:
            w = {-10.0f + 20.0f * t, -6.0f, 0.0f};
            break;
          case 1:
            w = {-10.0f + 20.0f * t, 6.0f, 0.0f};
            break;
          case 2:
            w = {-10.0f, -6.0f + 12.0f * t, 0.0f};
            break;
          default:
            w = {10.0f, -6.0f + 12.0f * t, 0.0f};
            break;
        }
      }
      pts.push_back((pose.inverse() * w.cast<double>()).cast<float>());
    }
    scans.push_back(std::make_unique<IndexedScan>(pts, pose));
  }
  return scans;
}

void windowGrowth(benchmark::State& state) {
  const std::size_t total = static_cast<std::size_t>(state.range(0));
  const auto scans = syntheticWindow(total / 11);
  std::vector<const IndexedScan*> window;
  std::vector<int> offsets;
  for (int s = 1; s <= 10; ++s) {
    window.push_back(scans[static_cast<std::size_t>(s)].get());
    offsets.push_back(s);
  }
  ClassifierParams p;
  bool sparse = false;
  for (auto _ : state) {
    const WindowResult r = classifyWindow(*scans[0], window, offsets, p);
    sparse = r.sparse;
    benchmark::DoNotOptimize(r.labels.data());
  }
  state.counters["points"] = static_cast<double>(total);
  state.counters["sparse"] = sparse ? 1 : 0;
  state.counters["per_point"] =
      benchmark::Counter(static_cast<double>(total),
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(windowGrowth)
    ->Arg(1000)
    ->Arg(3000)
    ->Arg(10000)
    ->Arg(30000)
    ->Arg(100000)
    ->Unit(benchmark::kMillisecond);

// ---- the Ceres relaxation baseline ------------------------------------------------------------
/// Graphs of real windows (robotdata1.log, window 10), the same the landscape solver sees.
const std::vector<SignedGraph>& realGraphs() {
  static std::vector<SignedGraph> graphs = [] {
    const auto scans = firstScans(60);
    std::vector<std::unique_ptr<IndexedScan>> index;
    for (const auto& s : scans) index.push_back(indexScan(s));
    std::vector<SignedGraph> out;
    for (std::size_t k = 10; k < 50 && out.size() < 4; k += 10) {
      std::vector<const IndexedScan*> window;
      std::vector<int> offsets;
      for (int a = -5; a <= 5; ++a)
        if (a != 0) {
          window.push_back(index[k + static_cast<std::size_t>(a)].get());
          offsets.push_back(a);
        }
      SignedGraph g;
      ClassifierParams p;
      p.solver = Solver::Descent;
      classifyWindow(*index[k], window, offsets, p, {}, &g);
      out.push_back(g);
    }
    return out;
  }();
  return graphs;
}

struct AttractResidual {  // w > 0: sqrt(w) (u_i - u_j) pulls them together
  double s;
  template <typename T>
  bool operator()(const T* ui, const T* uj, T* r) const {
    r[0] = T(s) * (ui[0] - uj[0]);
    return true;
  }
};
struct RepelResidual {  // w < 0: sqrt(-w) (1 - (u_i - u_j)^2) pushes them apart
  double s;
  template <typename T>
  bool operator()(const T* ui, const T* uj, T* r) const {
    const T d = ui[0] - uj[0];
    r[0] = T(s) * (T(1.0) - d * d);
    return true;
  }
};
struct BinaryPenalty {  // sqrt(lambda) u (1 - u): the penalty towards 0 or 1
  double s;
  template <typename T>
  bool operator()(const T* u, T* r) const {
    r[0] = T(s) * u[0] * (T(1.0) - u[0]);
    return true;
  }
};

std::vector<std::uint8_t> ceresRelaxation(const SignedGraph& g) {
  std::vector<double> u(g.n);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> jitter(-0.05, 0.05);
  for (auto& v : u) v = 0.5 + jitter(rng);
  ceres::Problem problem;
  for (std::size_t i = 0; i < g.n; ++i) {
    problem.AddParameterBlock(&u[i], 1);
    problem.SetParameterLowerBound(&u[i], 0, 0.0);
    problem.SetParameterUpperBound(&u[i], 0, 1.0);
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<BinaryPenalty, 1, 1>(new BinaryPenalty{1.0}),
                             nullptr, &u[i]);
    for (std::size_t j = i + 1; j < g.n; ++j) {
      const double w = g.weight(i, j);
      if (w > 0)
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<AttractResidual, 1, 1, 1>(new AttractResidual{std::sqrt(w)}),
            nullptr, &u[i], &u[j]);
      else if (w < 0)
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<RepelResidual, 1, 1, 1>(new RepelResidual{std::sqrt(-w)}),
            nullptr, &u[i], &u[j]);
    }
  }
  ceres::Solver::Options options;
  options.max_num_iterations = 100;
  options.num_threads = 1;
  options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  std::vector<std::uint8_t> x(g.n);
  for (std::size_t i = 0; i < g.n; ++i) x[i] = u[i] > 0.5;
  return x;
}

void ceresBaseline(benchmark::State& state) {
  const auto& graphs = realGraphs();
  double energy = 0, nodes = 0;
  for (auto _ : state) {
    for (const auto& g : graphs) {
      const auto x = ceresRelaxation(g);
      energy += cutEnergy(g, x);
      nodes += static_cast<double>(g.n);
    }
  }
  state.counters["per_window"] =
      benchmark::Counter(static_cast<double>(graphs.size()),
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["energy"] = energy / static_cast<double>(state.iterations() * graphs.size());
  state.counters["nodes"] = nodes / static_cast<double>(state.iterations() * graphs.size());
}
BENCHMARK(ceresBaseline)->Unit(benchmark::kMillisecond)->Iterations(1);

/// The landscape solvers on the same graphs: Arg(0) descent from all-static, Arg(1) spectral start + descent.
void landscapeSolver(benchmark::State& state) {
  const auto& graphs = realGraphs();
  double energy = 0;
  for (auto _ : state) {
    for (const auto& g : graphs) {
      std::vector<std::uint8_t> x(g.n, 0);
      if (state.range(0) == 1) {
        const auto v = leadingEigenvector(g);
        double top = 0;
        for (double a : v) top = std::max(top, std::abs(a));
        for (std::size_t i = 0; i < g.n; ++i) x[i] = std::abs(v[i]) < 0.2 * top;
      }
      descend(g, x);
      energy += cutEnergy(g, x);
    }
  }
  state.counters["per_window"] =
      benchmark::Counter(static_cast<double>(graphs.size()),
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["energy"] = energy / static_cast<double>(state.iterations() * graphs.size());
}
BENCHMARK(landscapeSolver)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
}  // namespace

BENCHMARK_MAIN();
