// Invariants of the simulator: labels, ranges, occlusion, frames, determinism, the CMU reader.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "landscape/core/labels.h"
#include "landscape/core/trajectory.h"
#include "landscape/io/log_reader.h"
#include "landscape/sim/simulation.h"
#include "test_support.h"

using namespace landscape;
using landscape::test::runCli;
using landscape::test::TempDir;

namespace {
sim::SceneParams smallScene(const std::string& name, std::size_t scans = 150) {
  sim::SceneParams c = sim::namedScene(name);
  c.scans = scans;
  return c;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

/// Distance along the unit ray (o, d) to the nearest leg circle, infinity if none.
double nearestLeg(const Eigen::Vector2d& o, const Eigen::Vector2d& d,
                  const std::vector<Eigen::Vector2d>& legs) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& c : legs) {
    const Eigen::Vector2d oc = o - c;
    const double b = d.dot(oc), disc = b * b - (oc.squaredNorm() - sim::kLegRadius * sim::kLegRadius);
    if (disc < 0) continue;
    const double t = -b - std::sqrt(disc);
    if (t > 0) best = std::min(best, t);
  }
  return best;
}
}  // namespace

class SceneInvariants : public ::testing::TestWithParam<std::string> {};

TEST_P(SceneInvariants, DynamicBeamsEndOnLegsAndStaticBeamsOnWalls) {
  sim::Simulator simulator(smallScene(GetParam()));
  const OccupancyGrid& map = simulator.map();
  std::size_t scans = 0, dynamic = 0, checked_static = 0;
  simulator.run([](const sim::OdometryRecord&) {},
                [&](const sim::SimScan& s) {
                  ASSERT_EQ(s.labels.size(), 180u);
                  ++scans;
                  const Pose2D laser = compose(s.truth, {sim::kLaserOffset, 0.0, 0.0});
                  const Eigen::Vector2d o(laser.x, laser.y);
                  for (std::size_t i = 0; i < 180; ++i) {
                    const double a = laser.theta + simulator.beamAngle(i);
                    const Eigen::Vector2d d(std::cos(a), std::sin(a));
                    if (s.labels[i] == Label::Invalid) {
                      EXPECT_DOUBLE_EQ(s.ranges[i], sim::kNoReturnReading);
                      continue;
                    }
                    // measured = true range + noise, in 1 cm steps
                    EXPECT_NEAR(s.ranges[i], s.true_ranges[i], 6 * 0.01 + 0.005);
                    if (s.labels[i] == Label::Dynamic) {
                      ++dynamic;
                      ASSERT_GE(s.hit_person[i], 0);
                      EXPECT_NEAR(s.true_ranges[i], nearestLeg(o, d, s.legs), 1e-9);
                    } else if (s.hit_person[i] < 0) {
                      // a wall: just beyond the end point the true map is occupied
                      const Eigen::Vector2i c = map.cellOf(o + (s.true_ranges[i] + 1e-6) * d);
                      ASSERT_TRUE(map.inside(c.x(), c.y()));
                      EXPECT_GT(map.at(c.x(), c.y()), 0.5f) << "scan " << s.index << " beam " << i;
                      EXPECT_LT(s.true_ranges[i], nearestLeg(o, d, s.legs) + 1e-9);  // legs occlude walls
                      ++checked_static;
                    }
                  }
                });
  EXPECT_EQ(scans, 150u);
  EXPECT_GT(checked_static, 100u * 150u);
  if (GetParam() == "static")
    EXPECT_EQ(dynamic, 0u);
  else
    EXPECT_GT(dynamic, 0u);
}

INSTANTIATE_TEST_SUITE_P(Named, SceneInvariants,
                         ::testing::Values("sample", "crowd", "dominant-crowd", "slow", "static",
                                           "stop-and-go", "loop"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string n = info.param;
                           for (auto& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

TEST(Simulate, WritesACmuLogTheReaderAcceptsAndMatchingGroundTruth) {
  TempDir dir;
  const auto r = runCli("simulate --scene sample --scans 120 --out " + dir.path() + " --png");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto labels = readLabels(dir.file("sample.labels.csv"));
  ASSERT_EQ(labels.size(), 120u * 180u);  // 180 rows a scan, in input order
  for (std::size_t k = 0; k < labels.size(); ++k) {
    ASSERT_EQ(labels[k].scan, k / 180);
    ASSERT_EQ(labels[k].beam, k % 180);
  }
  auto reader = openLog(dir.file("sample.log"));
  EXPECT_EQ(reader->format(), Format::Cmu);
  Scan scan;
  std::size_t scans = 0;
  while (reader->next(scan)) {
    for (std::size_t i = 0; i < scan.size(); ++i)
      EXPECT_EQ(scan.hasReturn(i), labels[scans * 180 + i].label != Label::Invalid) << scans << " " << i;
    EXPECT_NEAR(std::hypot(scan.sensor.x - scan.odometry.x, scan.sensor.y - scan.odometry.y),
                sim::kLaserOffset, 1e-6);
    ++scans;
  }
  EXPECT_EQ(scans, 120u);
  EXPECT_EQ(reader->stats().odometry_records, 2u * 119u + 1u);  // 10 Hz odometry, 5 Hz scans
  const Trajectory truth = readTum(dir.file("sample.tum"));
  ASSERT_EQ(truth.size(), 120u);
  EXPECT_DOUBLE_EQ(truth[0].pose.x, 0.0);  // first pose at the origin with yaw 0
  EXPECT_DOUBLE_EQ(truth[0].pose.y, 0.0);
  EXPECT_DOUBLE_EQ(truth[0].pose.theta, 0.0);
  const OccupancyGrid map = readMapServer(dir.file("sample.map.yaml"));
  EXPECT_GT(map.width, 100);
  EXPECT_EQ(slurp(dir.file("sample.png")).substr(1, 3), "PNG");
  EXPECT_NE(slurp(dir.file("sample.json")).find("\"dynamic_fraction\""), std::string::npos);
}

TEST(Simulate, IsDeterministicForASeed) {
  TempDir a, b, c;
  ASSERT_EQ(runCli("simulate --scene crowd --scans 80 --seed 7 --out " + a.path()).exit_code, 0);
  ASSERT_EQ(runCli("simulate --scene crowd --scans 80 --seed 7 --out " + b.path()).exit_code, 0);
  ASSERT_EQ(runCli("simulate --scene crowd --scans 80 --seed 8 --out " + c.path()).exit_code, 0);
  for (const char* f : {"crowd.log", "crowd.labels.csv", "crowd.tum", "crowd.map.pgm"})
    EXPECT_EQ(slurp(a.file(f)), slurp(b.file(f))) << f;
  EXPECT_NE(slurp(a.file("crowd.log")), slurp(c.file("crowd.log")));
}

TEST(Simulate, OdometryDriftGrowsWithTheNoiseLevel) {
  auto finalError = [](const std::string& level) {
    sim::SceneParams c = smallScene("static", 400);
    c.odometry_noise = level;
    sim::Simulator s(c);
    double error = 0;
    s.run([](const sim::OdometryRecord&) {},
          [&](const sim::SimScan& scan) {
            error = std::hypot(scan.truth.x - scan.odometry.x, scan.truth.y - scan.odometry.y);
          });
    return error;
  };
  EXPECT_LT(finalError("none"), 1e-9);
  EXPECT_LT(finalError("good"), finalError("bad"));
}

TEST(Simulate, RejectsBadOptions) {
  TempDir dir;
  EXPECT_EQ(runCli("simulate --scene nope --out " + dir.path()).exit_code, 2);
  EXPECT_EQ(runCli("simulate --scene wean --out " + dir.path()).exit_code, 2);  // needs --wean-map
  EXPECT_EQ(runCli("simulate --scene sample --speed-min 2 --speed-max 1 --out " + dir.path()).exit_code, 2);
}

TEST(BundledSample, IsWhatTheSimulatorWritesToday) {
  // data/sample is regenerated with: build/bin/landscape simulate --scene sample --out data/sample --png
  TempDir dir;
  ASSERT_EQ(runCli("simulate --scene sample --out " + dir.path() + " --png").exit_code, 0);
  for (const char* f :
       {"sample.log", "sample.labels.csv", "sample.tum", "sample.map.pgm", "sample.map.yaml", "sample.png"})
    EXPECT_EQ(slurp(dir.file(f)), slurp(landscape::test::sourcePath(std::string("data/sample/") + f)))
        << f << " is stale: regenerate data/sample (see README)";
}

TEST(SimulateNoise, AddsDriftToTheOdometryAndKeepsEverythingElse) {
  TempDir dir;
  const auto original = landscape::test::sourcePath("data/sample/sample.log");
  ASSERT_EQ(runCli("simulate noise " + original + " --out " + dir.file("none.log") + " --odometry-noise none")
                .exit_code,
            0);
  ASSERT_EQ(runCli("simulate noise " + original + " --out " + dir.file("bad.log") +
                   " --odometry-noise bad --seed 3")
                .exit_code,
            0);
  auto a = openLog(original), b = openLog(dir.file("none.log")), c = openLog(dir.file("bad.log"));
  Scan sa, sb, sc;
  double drift = 0;
  std::size_t n = 0;
  while (a->next(sa)) {
    ASSERT_TRUE(b->next(sb));
    ASSERT_TRUE(c->next(sc));
    EXPECT_EQ(sa.ranges, sc.ranges);                  // only poses change
    EXPECT_NEAR(sa.odometry.x, sb.odometry.x, 1e-6);  // "none" reproduces the poses
    EXPECT_NEAR(sa.odometry.theta, sb.odometry.theta, 1e-6);
    // the laser keeps its place on the robot
    const Pose2D mount_a = between(sa.odometry, sa.sensor), mount_c = between(sc.odometry, sc.sensor);
    EXPECT_NEAR(mount_a.x, mount_c.x, 1e-4);
    EXPECT_NEAR(mount_a.theta, mount_c.theta, 1e-4);
    drift = std::hypot(sa.odometry.x - sc.odometry.x, sa.odometry.y - sc.odometry.y);
    ++n;
  }
  EXPECT_FALSE(c->next(sc));
  EXPECT_EQ(n, 300u);
  EXPECT_GT(drift, 0.05);  // bad odometry drifts away
  EXPECT_EQ(runCli("simulate noise " + dir.write("x.pcd", "VERSION .7\n") + " --out " + dir.file("y.log"))
                .exit_code,
            2);
}
