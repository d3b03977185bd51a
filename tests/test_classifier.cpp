// The solvers against the exact minimum, and the classifier on simulated windows.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "landscape/classifier/landscape_classifier.h"
#include "landscape/classifier/scan_classifier.h"
#include "landscape/eval/evaluation.h"
#include "landscape/io/log_reader.h"
#include "landscape/sim/simulation.h"
#include "test_support.h"

using namespace landscape;

namespace {
/// A planted partition: two groups (sizes a, b), attractive inside (+1 with noise), repulsive
/// across (-1 with noise), with a fraction of flipped signs.
SignedGraph planted(std::size_t a, std::size_t b, double flip, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  SignedGraph g;
  g.n = a + b;
  g.weights.assign(g.n * g.n, 0.0f);
  for (std::size_t i = 0; i < g.n; ++i)
    for (std::size_t j = i + 1; j < g.n; ++j) {
      double w = ((i < a) == (j < a) ? 1.0 : -1.0) * (0.5 + u(rng));
      if (u(rng) < flip) w = -w;
      g.weights[i * g.n + j] = g.weights[j * g.n + i] = static_cast<float>(w);
    }
  return g;
}

SignedGraph randomGraph(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SignedGraph g;
  g.n = n;
  g.weights.assign(n * n, 0.0f);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      g.weights[i * n + j] = g.weights[j * n + i] = static_cast<float>(u(rng));
  return g;
}

/// A sparse copy of a dense graph.
SignedGraph sparseCopy(const SignedGraph& d) {
  SignedGraph s;
  s.n = d.n;
  s.dense = false;
  s.adjacency.resize(d.n);
  for (std::size_t i = 0; i < d.n; ++i)
    for (std::size_t j = 0; j < d.n; ++j)
      if (i != j) s.adjacency[i].push_back({static_cast<int>(j), d.weights[i * d.n + j]});
  return s;
}
}  // namespace

class Solvers : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(Solvers, DescentNeverRaisesTheEnergyAndStopsAtALocalMinimum) {
  const SignedGraph g = randomGraph(16, GetParam());
  std::vector<std::uint8_t> x(g.n);
  std::mt19937_64 rng(GetParam());
  for (auto& v : x) v = rng() & 1u;
  const double before = cutEnergy(g, x);
  descend(g, x);
  const double after = cutEnergy(g, x);
  EXPECT_LE(after, before + 1e-9);
  for (std::size_t k = 0; k < g.n; ++k) {  // no single flip lowers it further
    auto y = x;
    y[k] ^= 1;
    EXPECT_GE(cutEnergy(g, y), after - 1e-6);
  }
  const auto best = exactMinimum(g);
  EXPECT_LE(cutEnergy(g, best), after + 1e-9);  // the exact minimum is a lower bound
}

TEST_P(Solvers, DescentAndSpectralFindThePlantedPartitionLikeTheExactSolver) {
  const SignedGraph g = planted(12, 6, 0.05, GetParam());
  const auto exact = exactMinimum(g);
  std::vector<std::uint8_t> x(g.n, 0);
  descend(g, x);
  EXPECT_NEAR(cutEnergy(g, x), cutEnergy(g, exact), 1e-6);
  const auto v = leadingEigenvector(g);
  double top = 0;
  for (double a : v) top = std::max(top, std::abs(a));
  std::vector<std::uint8_t> s(g.n);
  for (std::size_t i = 0; i < g.n; ++i) s[i] = std::abs(v[i]) < 0.2 * top;
  descend(g, s);
  EXPECT_NEAR(cutEnergy(g, s), cutEnergy(g, exact), 1e-6);
  for (std::size_t i = 0; i < 12; ++i) EXPECT_EQ(exact[i], exact[0]);  // the planted groups
  for (std::size_t i = 12; i < 18; ++i) EXPECT_NE(exact[i], exact[0]);
}

TEST_P(Solvers, SparseAndDenseGraphsAgree) {
  const SignedGraph d = randomGraph(20, GetParam() + 100);
  const SignedGraph s = sparseCopy(d);
  std::vector<std::uint8_t> x(d.n, 0), y(d.n, 0);
  descend(d, x);
  descend(s, y);
  EXPECT_EQ(x, y);
  EXPECT_NEAR(cutEnergy(d, x), cutEnergy(s, y), 1e-6);
}

TEST_P(Solvers, KeepingBothGroupsNeverEmptiesOne) {
  SignedGraph g = planted(10, 0, 0.0, GetParam());  // everyone wants to be together
  std::vector<std::uint8_t> x(g.n, 0);
  x[3] = 1;
  descend(g, x, true);
  EXPECT_GT(std::count(x.begin(), x.end(), 1), 0);
  const auto e = exactMinimum(g, true);
  EXPECT_GT(std::count(e.begin(), e.end(), 1), 0);
  std::vector<std::uint8_t> free_x(g.n, 0);
  free_x[3] = 1;
  descend(g, free_x, false);  // allowed to merge: one group
  EXPECT_EQ(std::count(free_x.begin(), free_x.end(), 1), 0);
}

INSTANTIATE_TEST_SUITE_P(Seeds, Solvers, ::testing::Values(1u, 2u, 3u, 4u, 5u));

namespace {
/// Classifies a simulated scene with the defaults and returns (TP, FP, FN, TN, valid beams).
LabelMetrics classifyScene(const std::string& name, std::size_t scans, Solver solver = Solver::Spectral) {
  landscape::test::TempDir dir;
  const auto r = landscape::test::runCli("simulate --scene " + name + " --scans " + std::to_string(scans) +
                                         " --out " + dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto truth = readLabels(dir.file(name + ".labels.csv"));
  ClassifierParams params;
  params.solver = solver;
  ScanStreamClassifier classifier(params);
  auto reader = openLog(dir.file(name + ".log"));
  LabelMetrics m;
  classifyStream(*reader, classifier, [&](const ClassifiedScan& c) {
    for (std::size_t b = 0; b < c.beam_labels.size(); ++b) {
      const Label t = truth[c.scan.index * 180 + b].label;
      EXPECT_EQ(t == Label::Invalid, c.beam_labels[b] == Label::Invalid);
      if (t == Label::Invalid) continue;
      const bool pd = c.beam_labels[b] == Label::Dynamic, td = t == Label::Dynamic;
      (pd && td ? m.true_positive : pd ? m.false_positive : td ? m.false_negative : m.true_negative)++;
    }
  });
  finishLabelMetrics(m);
  return m;
}
}  // namespace

TEST(IndexedScan, AHintOnlySpeedsTheNearestPointSearchUp) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-5.0f, 5.0f);
  std::vector<Eigen::Vector3f> points(1500);
  for (auto& p : points) p = {u(rng), u(rng), 0.3f * u(rng)};
  const IndexedScan scan(points, Eigen::Isometry3d::Identity());
  const float gate = 0.5f;
  int last = -1, found = 0;
  for (int q = 0; q < 2000; ++q) {
    const Eigen::Vector3f query(u(rng), u(rng), 0.3f * u(rng));
    const int plain = scan.nearest(query, gate);
    found += plain >= 0;
    // hints: none, out of range, the last answer, a random point, the answer itself
    for (const int hint : {-1, 1 << 20, last, static_cast<int>(rng() % points.size()), plain})
      ASSERT_EQ(scan.nearest(query, gate, hint), plain) << "query " << q << ", hint " << hint;
    if (plain >= 0) last = plain;
  }
  EXPECT_GT(found, 1000);  // the gate lets most queries find a point, and some not
  EXPECT_LT(found, 2000);
}

TEST(Classifier, AWindowWithNobodyMovingHasAlmostNoDynamicPoints) {
  const LabelMetrics m = classifyScene("static", 150);
  EXPECT_LT(m.predicted_dynamic_rate, 0.005);  // the target: at most 0.5 % of beams
}

namespace {
/// A robot turning in place (7 deg a scan, as loop5's does at its start) in a 1.4 m wide
/// corridor closed 8 m ahead and behind: nothing moves, and far down the corridor its walls are
/// seen edge-on (incidence beyond 83 deg, one beam's return metres from the next's).
std::vector<Scan> turningInACorridor(std::size_t scans) {
  const std::vector<std::array<double, 4>> walls{
      {-8, 0.7, 8, 0.7}, {-8, -0.7, 8, -0.7}, {8, -0.7, 8, 0.7}, {-8, -0.7, -8, 0.7}};
  std::vector<Scan> out(scans);
  for (std::size_t s = 0; s < scans; ++s) {
    Scan& scan = out[s];
    scan.index = s;
    scan.timestamp = 0.2 * static_cast<double>(s);
    scan.odometry = scan.sensor = {0.0, 0.0, 0.12 * static_cast<double>(s)};
    scan.angle_min = static_cast<float>(-M_PI / 2);
    scan.angle_increment = static_cast<float>(M_PI / 180);
    scan.range_max = 8.0f;
    for (int b = 0; b < 181; ++b) {
      const double a = scan.odometry.theta + scan.angle_min + b * scan.angle_increment;
      const double dx = std::cos(a), dy = std::sin(a);
      double best = 1e9;
      for (const auto& w : walls) {  // ray-segment intersection
        const double ex = w[2] - w[0], ey = w[3] - w[1];
        const double den = dx * ey - dy * ex;
        if (std::abs(den) < 1e-12) continue;
        const double t = (w[0] * ey - w[1] * ex) / den, u = (w[0] * dy - w[1] * dx) / den;
        if (t > 0 && u >= 0 && u <= 1) best = std::min(best, t);
      }
      const bool hit = best < scan.range_max;
      scan.ranges.push_back(hit ? static_cast<float>(best) : scan.range_max);
      scan.hit.push_back(hit ? 1 : 0);
    }
  }
  return out;
}
}  // namespace

TEST(Classifier, AWallSeenEdgeOnWhileTurningInPlaceStaysStatic) {
  ScanStreamClassifier classifier(ClassifierParams{});
  std::vector<ClassifiedScan> done;
  for (const Scan& scan : turningInACorridor(30)) classifier.push(scan, done);
  classifier.finish(done);
  ASSERT_EQ(done.size(), 30u);
  std::size_t returns = 0, dynamic = 0;
  for (const auto& c : done)
    for (std::size_t i = 0; i < c.scan.size(); ++i) {
      returns += c.scan.hasReturn(i);
      dynamic += c.beam_labels[i] == Label::Dynamic;
    }
  EXPECT_GT(returns, 3000u);
  EXPECT_LT(dynamic * 500, returns) << dynamic << " of " << returns << " returns dynamic";  // under 0.2 %
}

TEST(Classifier, FindsSparseWalkers) {
  const LabelMetrics m = classifyScene("sparse", 200);
  EXPECT_GT(m.iou, 0.85);
  EXPECT_GT(m.recall, 0.95);
  EXPECT_GT(m.static_accuracy, 0.995);  // at most 0.5 % of the static beams called dynamic
}

TEST(Classifier, DescentAndSpectralAgreeOnAScene) {
  const LabelMetrics a = classifyScene("crowd", 80, Solver::Spectral);
  const LabelMetrics b = classifyScene("crowd", 80, Solver::Descent);
  EXPECT_GT(a.iou, 0.85);
  EXPECT_NEAR(a.iou, b.iou, 0.02);
}

TEST(Classifier, ExactSolverOnATinyWindowMatchesDescent) {
  // 12 points on two walls and 3 on a walker, three scans: small enough for brute force.
  auto make = [](float walker_y, double robot_x) {
    std::vector<Eigen::Vector3f> pts;
    for (int i = 0; i < 6; ++i) pts.emplace_back(4.0f - static_cast<float>(robot_x), -1.0f + 0.4f * i, 0.0f);
    for (int i = 0; i < 6; ++i) pts.emplace_back(1.0f + 0.4f * i - static_cast<float>(robot_x), 2.5f, 0.0f);
    for (int i = 0; i < 3; ++i)
      pts.emplace_back(2.0f + 0.05f * i - static_cast<float>(robot_x), walker_y, 0.0f);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation().x() = robot_x;
    return std::make_unique<IndexedScan>(pts, pose);
  };
  // four window scans: the classifier abstains with fewer than min_window (4)
  auto ref = make(0.0f, 0.0), w1 = make(0.25f, 0.1), w2 = make(0.5f, 0.2), w3 = make(0.75f, 0.3),
       w4 = make(1.0f, 0.4);
  ClassifierParams p;
  p.object_extent = 0.0;
  for (Solver s : {Solver::Exact, Solver::Descent, Solver::Spectral}) {
    p.solver = s;
    const WindowResult r = classifyWindow(*ref, {w1.get(), w2.get(), w3.get(), w4.get()}, {1, 2, 3, 4}, p);
    EXPECT_FALSE(r.abstained);
    for (int i = 0; i < 12; ++i)
      EXPECT_EQ(r.labels[static_cast<std::size_t>(i)], Label::Static) << solverName(s) << " " << i;
    for (int i = 12; i < 15; ++i)
      EXPECT_EQ(r.labels[static_cast<std::size_t>(i)], Label::Dynamic) << solverName(s) << " " << i;
  }
}

TEST(Classifier, FlagsAWindowWithNoRigidGroup) {
  // Nothing but 40 people walking in all directions at 0.75-1.5 m/s (5 scans a second), no wall
  // in view: no group is rigid.
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<Eigen::Vector3f> start, velocity;
  for (int p = 0; p < 40; ++p) {
    start.emplace_back(3.0f + 2.0f * u(rng), 3.0f * u(rng), 0.0f);
    const float heading = 3.14159f * u(rng), speed = 0.225f + 0.075f * u(rng);
    velocity.emplace_back(speed * std::cos(heading), speed * std::sin(heading), 0.0f);
  }
  std::vector<std::unique_ptr<IndexedScan>> scans;
  for (int s = 0; s < 5; ++s) {
    std::vector<Eigen::Vector3f> pts;
    for (int p = 0; p < 40; ++p)
      for (int k = 0; k < 3; ++k)
        pts.push_back(start[static_cast<std::size_t>(p)] +
                      static_cast<float>(s) * velocity[static_cast<std::size_t>(p)] +
                      Eigen::Vector3f(0.03f * k, 0, 0));
    scans.push_back(std::make_unique<IndexedScan>(pts, Eigen::Isometry3d::Identity()));
  }
  ClassifierParams p;
  const WindowResult r = classifyWindow(
      *scans[0], {scans[1].get(), scans[2].get(), scans[3].get(), scans[4].get()}, {1, 2, 3, 4}, p);
  EXPECT_FALSE(r.reliable) << "nodes " << r.nodes << " partial " << r.partial << " residual "
                           << r.rigid_residual << " dynamic "
                           << std::count(r.labels.begin(), r.labels.end(), Label::Dynamic);
  // while the same window with a wall added (and nobody moving) is reliable and all static
  std::vector<Eigen::Vector3f> wall;
  for (int i = 0; i < 100; ++i) wall.emplace_back(5.0f, -2.5f + 0.05f * i, 0.0f);
  std::vector<std::unique_ptr<IndexedScan>> still;
  for (int s = 0; s < 5; ++s)
    still.push_back(std::make_unique<IndexedScan>(wall, Eigen::Isometry3d::Identity()));
  const WindowResult q = classifyWindow(
      *still[0], {still[1].get(), still[2].get(), still[3].get(), still[4].get()}, {1, 2, 3, 4}, p);
  EXPECT_TRUE(q.reliable);
  EXPECT_EQ(std::count(q.labels.begin(), q.labels.end(), Label::Dynamic), 0);
}

// ---- the window's evidence: reach, alignment, abstention ---------------------------------------
namespace {
/// Two perpendicular walls and a 3-point walker crossing at 1.25 m/s (0.25 m a scan), seen from a
/// robot at x = robot_x; the scan's odometry pose puts the robot at odometry_x.
std::unique_ptr<IndexedScan> wallsAndWalker(float walker_y, double robot_x, double odometry_x) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 30; ++i) pts.emplace_back(4.0f - static_cast<float>(robot_x), -1.5f + 0.1f * i, 0.0f);
  for (int i = 0; i < 30; ++i) pts.emplace_back(0.5f + 0.1f * i - static_cast<float>(robot_x), 2.5f, 0.0f);
  for (int i = 0; i < 3; ++i)
    pts.emplace_back(2.0f + 0.05f * i - static_cast<float>(robot_x), walker_y, 0.0f);
  Eigen::Isometry3d odometry = Eigen::Isometry3d::Identity(), truth = Eigen::Isometry3d::Identity();
  odometry.translation().x() = odometry_x;
  truth.translation().x() = robot_x;
  auto scan = std::make_unique<IndexedScan>(pts, odometry);
  scan->setMatchedPose(truth);
  return scan;
}

/// Classifies scans[0] against scans[1..], offsets 1, 2, ...
WindowResult classifyFirst(const std::vector<std::unique_ptr<IndexedScan>>& scans,
                           const ClassifierParams& p = {}) {
  std::vector<const IndexedScan*> window;
  std::vector<int> offsets;
  for (std::size_t a = 1; a < scans.size(); ++a) {
    window.push_back(scans[a].get());
    offsets.push_back(static_cast<int>(a));
  }
  return classifyWindow(*scans[0], window, offsets, p);
}
}  // namespace

TEST(ClassifierEvidence, ScansBeyondTheReachGiveNoEvidenceAndTheWindowAbstains) {
  // the robot drives 1 m a scan (a sparse log): every window scan is beyond window_reach (1.5 m)
  // but the first, so the window holds one scan and abstains: every point static
  std::vector<std::unique_ptr<IndexedScan>> scans;
  for (int a = 0; a <= 6; ++a) scans.push_back(wallsAndWalker(-1.0f + 0.25f * a, -1.0 * a, -1.0 * a));
  const WindowResult far = classifyFirst(scans);
  EXPECT_TRUE(far.abstained);
  EXPECT_FALSE(far.reliable);
  EXPECT_EQ(far.window_scans, 1u);
  for (Label l : far.labels) EXPECT_EQ(l, Label::Static);
  // the same robot at 0.1 m a scan: all six within reach, the walker found
  scans.clear();
  for (int a = 0; a <= 6; ++a) scans.push_back(wallsAndWalker(-1.0f + 0.25f * a, -0.1 * a, -0.1 * a));
  const WindowResult near = classifyFirst(scans);
  EXPECT_FALSE(near.abstained);
  EXPECT_EQ(near.window_scans, 6u);
  for (std::size_t i = 0; i < 60; ++i) EXPECT_EQ(near.labels[i], Label::Static) << i;
  for (std::size_t i = 60; i < 63; ++i) EXPECT_EQ(near.labels[i], Label::Dynamic) << i;
}

TEST(ClassifierEvidence, AWrongOdometryIsOvercomeByTheMatchedPoses) {
  // The robot backs up 0.1 m a scan while its odometry says it drives forward 0.1 m (fr079's
  // wheels in places): from scan 3 on the odometry is off by more than the alignment's gate.
  auto scene = [](bool matched) {
    std::vector<std::unique_ptr<IndexedScan>> scans;
    for (int a = 0; a <= 6; ++a) {
      auto s = wallsAndWalker(-1.0f + 0.25f * a, -0.1 * a, 0.1 * a);
      if (!matched) s->setMatchedPose(s->pose());  // no second estimate: the odometry only
      scans.push_back(std::move(s));
    }
    return classifyFirst(scans);
  };
  const WindowResult with = scene(true);
  EXPECT_FALSE(with.abstained);
  EXPECT_EQ(with.window_scans, 6u);
  for (std::size_t i = 0; i < 60; ++i) EXPECT_EQ(with.labels[i], Label::Static) << i;
  for (std::size_t i = 60; i < 63; ++i) EXPECT_EQ(with.labels[i], Label::Dynamic) << i;
  // the odometry alone: the scans 0.6 m and more off slide along the wall parallel to the error
  // (it still explains a third of the reference, above min_alignment_share), the other wall's
  // points lose their correspondences and come out dynamic: what the matched start prevents
  const WindowResult without = scene(false);
  std::size_t walls_dynamic = 0;
  for (std::size_t i = 0; i < 60; ++i) walls_dynamic += without.labels[i] == Label::Dynamic;
  EXPECT_GT(walls_dynamic, 10u);
}
