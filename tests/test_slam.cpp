// The SE(2) pose graph, and landscape slam end to end on the bundled sample.
#include <cmath>
#include <fstream>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "landscape/evaluation.h"
#include "landscape/pose_graph.h"
#include "landscape/trajectory.h"
#include "test_support.h"

using namespace landscape;

TEST(PoseGraph, ALoopClosureRemovesTheDriftOfASquare) {
  // A 4 m square driven in 40 steps; odometry turns 1 degree too much each step.
  std::vector<Pose2D> truth{{0, 0, 0}};
  for (int i = 1; i <= 40; ++i) {
    const Pose2D step = (i % 10 == 0) ? Pose2D{0.4, 0, M_PI / 2} : Pose2D{0.4, 0, 0};
    truth.push_back(compose(truth.back(), step));
  }
  PoseGraph2D g;
  g.addPose(truth[0]);
  Pose2D odometry = truth[0];
  for (int i = 1; i <= 40; ++i) {
    Pose2D z = between(truth[static_cast<std::size_t>(i - 1)], truth[static_cast<std::size_t>(i)]);
    z.theta += M_PI / 180.0;
    odometry = compose(odometry, z);
    g.addPose(odometry);
    g.addEdge({i - 1, i, z, Eigen::Vector3d(100, 100, 400).asDiagonal(), false});
  }
  auto error = [&] {
    double e = 0;
    for (std::size_t i = 0; i < truth.size(); ++i) e = std::max(e, std::hypot(g.poses()[i].x - truth[i].x, g.poses()[i].y - truth[i].y));
    return e;
  };
  const double before = error();
  g.addEdge({0, 40, between(truth[0], truth[40]), Eigen::Vector3d(1e4, 1e4, 1e4).asDiagonal(), true});
  g.optimise(100, 10.0);
  EXPECT_GT(before, 0.5);
  EXPECT_LT(error(), 0.2 * before);
  EXPECT_DOUBLE_EQ(g.poses()[0].x, 0.0);  // the first pose stays fixed
}

TEST(SlamCli, WritesTrajectoryLabelsAndSummaryForTheSample) {
  landscape::test::TempDir dir;
  const auto sample = landscape::test::sourcePath("data/sample/sample");
  const auto r = landscape::test::runCli("slam " + sample + ".log --out " + dir.file("out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Trajectory t = readTum(dir.file("out/trajectory.tum"));
  ASSERT_EQ(t.size(), 300u);
  EXPECT_DOUBLE_EQ(t[0].pose.x, 0.0);
  EXPECT_DOUBLE_EQ(t[0].pose.theta, 0.0);
  const TrajectoryMetrics m = evaluateTrajectory(t, readTum(sample + ".tum"), true);
  EXPECT_LT(m.ate_rmse, 0.1);
  std::ifstream js(dir.file("out/summary.json"));
  const auto j = nlohmann::json::parse(js);
  EXPECT_EQ(j["scans"], 300);
  EXPECT_GT(j["real_time_factor"].get<double>(), 1.0);
  EXPECT_TRUE(j["loop_closures"].contains("accepted"));
  EXPECT_EQ(landscape::test::countEntries(dir.file("out")), 3u);
  const auto odo = landscape::test::runCli("slam " + sample + ".log --odometry-only --out " + dir.file("odo"));
  ASSERT_EQ(odo.exit_code, 0) << odo.err;
  EXPECT_EQ(readTum(dir.file("odo/trajectory.tum")).size(), 300u);
}
