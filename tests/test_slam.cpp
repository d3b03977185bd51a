// The SE(2) pose graph, and landscape slam end to end on the bundled sample.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <zlib.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "landscape/core/trajectory.h"
#include "landscape/eval/evaluation.h"
#include "landscape/io/cloud_io.h"
#include "landscape/io/log_reader.h"
#include "landscape/map/occupancy_grid.h"
#include "landscape/registration/correlative_matcher.h"
#include "landscape/registration/registration.h"
#include "landscape/slam/pose_graph.h"
#include "landscape/slam/slam2d.h"
#include "test_support.h"

using namespace landscape;

extern char** environ;  // for posix_spawn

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
    for (std::size_t i = 0; i < truth.size(); ++i)
      e = std::max(e, std::hypot(g.poses()[i].x - truth[i].x, g.poses()[i].y - truth[i].y));
    return e;
  };
  const double before = error();
  g.addEdge({0, 40, between(truth[0], truth[40]), Eigen::Vector3d(1e4, 1e4, 1e4).asDiagonal(), true});
  g.optimise(100, 10.0);
  EXPECT_GT(before, 0.5);
  EXPECT_LT(error(), 0.2 * before);
  EXPECT_DOUBLE_EQ(g.poses()[0].x, 0.0);  // the first pose stays fixed
}

TEST(Registration, NoReturnsAtTheOriginNeverEnter) {
  // the koide pair: about 5000 points of each scan at (0, 0, 0) pinned GICP at the identity
  const auto k = landscape::test::sharedData("registration-pairs/koide/");
  std::vector<Eigen::Vector3f> source, target;
  for (const auto& p : loadCloud(k + "251371071.pcd")) source.emplace_back(p.x, p.y, p.z);
  for (const auto& p : loadCloud(k + "251370668.pcd")) target.emplace_back(p.x, p.y, p.z);
  const auto zeros = [](const std::vector<Eigen::Vector3f>& v) {
    return static_cast<std::size_t>(
        std::count_if(v.begin(), v.end(), [](const Eigen::Vector3f& p) { return p.norm() < 1e-3f; }));
  };
  ASSERT_GT(zeros(source) + zeros(target), 9000u);
  const RegistrationResult r = registerClouds(source, target, autoRegistrationParams(source, target));
  EXPECT_EQ(r.no_returns, zeros(source) + zeros(target));
  const Eigen::Isometry3d E = readTransform(k + "T_target_source.txt").inverse() * r.T_target_source;
  EXPECT_LT(E.translation().norm(), 0.05);
  // the voxel: 1/30 of the returns' median range, clamped
  EXPECT_NEAR(autoVoxel({{3.0f, 0, 0}, {0, 0, 0}}, {{0, 3.0f, 0}}), 0.1, 1e-12);
  EXPECT_EQ(autoVoxel({{0.3f, 0, 0}}, {}), kMinAutoVoxel);
  EXPECT_EQ(autoVoxel({{300.0f, 0, 0}}, {}), kMaxAutoVoxel);
}

TEST(Registration, ResidualFitnessIgnoresTheGapsBetweenSparseSamplesOfAWall) {
  // Two walls 2 m apart seen densely (2 cm) and, as the target, sampled every 0.4 m: aligned
  // exactly, a point's nearest target sample is up to 0.2 m away (mean square 0.2^2 / 3), but it
  // lies on the target's line, so the point-to-line residual that loop closures test is ~0.
  auto walls = [](double step) {
    std::vector<Eigen::Vector3f> pts;
    for (double x = 0.0; x <= 4.0 + 1e-9; x += step) pts.emplace_back(static_cast<float>(x), 0.0f, 0.0f);
    for (double y = 1.0; y <= 3.0 + 1e-9; y += step) pts.emplace_back(6.0f, static_cast<float>(y), 0.0f);
    return pts;
  };
  RegistrationParams st;
  st.method = RegistrationMethod::Plane;
  st.planar = true;
  st.max_distance = 0.5;
  st.neighbours = 4;
  const RegistrationResult r = registerClouds(walls(0.02), walls(0.4), st);
  EXPECT_LT(r.T_target_source.translation().norm(), 0.01);
  EXPECT_GT(r.fitness, 0.01);
  EXPECT_LT(r.residual_fitness, 1e-4);
  EXPECT_GT(r.inlier_ratio, 0.99);
}

TEST(Registration, APriorHoldsThePoseWhereThePointsLeaveItFree) {
  // a corridor: two walls 2 m apart along x. Point-to-line residuals fix y and yaw, not x; the
  // prior fixes x, and the walls overrule its wrong y
  std::vector<Eigen::Vector3f> corridor;
  for (double x = -10.0; x <= 10.0 + 1e-9; x += 0.05)
    for (float y : {-1.0f, 1.0f}) corridor.emplace_back(static_cast<float>(x), y, 0.0f);
  RegistrationParams st;
  st.method = RegistrationMethod::Plane;
  st.planar = true;
  st.max_distance = 0.5;
  st.neighbours = 8;
  const Eigen::Isometry3d init(Eigen::Translation3d(0.3, 0.05, 0.0));
  const RegistrationResult free = registerClouds(corridor, corridor, st, init);
  EXPECT_NEAR(free.T_target_source.translation().x(), 0.3, 0.03);  // nothing moves it along the axis
  EXPECT_NEAR(free.T_target_source.translation().y(), 0.0, 1e-3);
  PlanarPrior prior;
  prior.pose = Eigen::Translation3d(0.1, 0.2, 0.0) * Eigen::Isometry3d::Identity();
  prior.information = Eigen::Vector3d(4.0, 4.0, 16.0).asDiagonal();
  const RegistrationResult held = registerClouds(corridor, corridor, st, init, prior);
  EXPECT_NEAR(held.T_target_source.translation().x(), 0.1, 0.01);
  // 802 residuals against a prior of 4: y moves 0.2 * 4 / (802 + 4) = 1 mm toward the prior
  EXPECT_NEAR(held.T_target_source.translation().y(), 0.0, 2e-3);
  EXPECT_NEAR(Eigen::AngleAxisd(held.T_target_source.rotation()).angle(), 0.0, 1e-3);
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
  // trajectory, labels, summary, the map products (bt, pgm, yaml, png, static points) and the
  // list of them (.landscape-outputs)
  EXPECT_EQ(landscape::test::countEntries(dir.file("out")), 9u);
  EXPECT_TRUE(j["map"].contains("leaves"));
  // the map from the SLAM poses lies on the true map's walls once aligned, with few ghosts
  const MapMetrics map_metrics = evaluateMap(readMapServer(dir.file("out/map.yaml")),
                                             readMapServer(sample + ".map.yaml"), kMapTolerance, true);
  EXPECT_GT(map_metrics.precision, 0.95);
  EXPECT_LT(map_metrics.ghost_fraction, 0.02);
  const auto odo =
      landscape::test::runCli("slam " + sample + ".log --odometry-only --out " + dir.file("odo"));
  ASSERT_EQ(odo.exit_code, 0) << odo.err;
  EXPECT_EQ(readTum(dir.file("odo/trajectory.tum")).size(), 300u);
}

TEST(SlamCli, NoFilterSkipsTheClassifierAndReportsWhatTheFilterDid) {
  landscape::test::TempDir dir;
  const auto sample = landscape::test::sourcePath("data/sample/sample");
  const auto f = landscape::test::runCli("slam " + sample + ".log --no-png --out " + dir.file("f"));
  ASSERT_EQ(f.exit_code, 0) << f.err;
  const auto n =
      landscape::test::runCli("slam " + sample + ".log --no-png --no-filter --out " + dir.file("n"));
  ASSERT_EQ(n.exit_code, 0) << n.err;
  auto summary = [&](const std::string& name) {
    std::ifstream js(dir.file(name + "/summary.json"));
    return nlohmann::json::parse(js);
  };
  const auto jf = summary("f"), jn = summary("n");
  // the filter's run: the people it removed, the windows it abstained in, the closures it kept
  EXPECT_GT(jf["classifier"]["dynamic_beams"].get<int>(), 0);
  EXPECT_EQ(jf["classifier"]["abstained_windows"], 0);  // 0.09 m a scan: every window within reach
  EXPECT_EQ(jf["loop_closures"]["closures"].size(),
            jf["loop_closures"]["accepted"].get<std::size_t>() +
                jf["loop_closures"]["inconsistent"].get<std::size_t>());
  // --no-filter: no classification, every return static in labels.csv
  EXPECT_EQ(jn["time_ms"]["classify"].get<double>(), 0.0);
  EXPECT_EQ(jn["classifier"]["dynamic_beams"], 0);
  EXPECT_EQ(jn["classifier"]["valid_beams"], jf["classifier"]["valid_beams"]);
  std::ifstream labels(dir.file("n/labels.csv"));
  std::string text((std::istreambuf_iterator<char>(labels)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text.find("dynamic"), std::string::npos);
  EXPECT_NE(text.find(",static"), std::string::npos);
}

TEST(SlamCli, TheCorrelativeFrontEndTracksTheSampleToo) {
  landscape::test::TempDir dir;
  const auto sample = landscape::test::sourcePath("data/sample/sample");
  const auto r = landscape::test::runCli(
      "slam " + sample + ".log --correlative-front-end true --no-png --out " + dir.file("out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const TrajectoryMetrics m =
      evaluateTrajectory(readTum(dir.file("out/trajectory.tum")), readTum(sample + ".tum"), true);
  EXPECT_LT(m.ate_rmse, 0.1);
  const auto help = landscape::test::runCli("slam --help");
  EXPECT_NE(help.out.find("--correlative-front-end BOOLEAN=0"), std::string::npos) << help.out;
}

/// loop5 (DP-SLAM): the robot ends 4.6 m short of its start, its end scans see the start only
/// along the corridor; the default search must reach it and the closures stay consistent.
TEST(SlamCli, Loop5ClosesItsLoopWithTheDefaultSearch) {
  landscape::test::TempDir dir;
  const auto r = landscape::test::runCli("slam " + landscape::test::sharedData("dpslam-loop5/loop5.log") +
                                         " --no-png --out " + dir.file("out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream js(dir.file("out/summary.json"));
  const auto loops = nlohmann::json::parse(js)["loop_closures"];
  EXPECT_GE(loops["accepted"].get<int>(), 1) << loops;
  EXPECT_EQ(loops["inconsistent"].get<int>(), 0) << loops;
}

namespace {

/// A 6 m x 4 m room with a pillar, sampled every 2 cm: the target map of the matcher tests.
std::vector<Eigen::Vector3f> roomPoints() {
  std::vector<Eigen::Vector3f> pts;
  for (double t = 0; t <= 6.0; t += 0.02) {
    pts.emplace_back(float(t), 0.0f, 0.0f);
    pts.emplace_back(float(t), 4.0f, 0.0f);
  }
  for (double t = 0; t <= 4.0; t += 0.02) {
    pts.emplace_back(0.0f, float(t), 0.0f);
    pts.emplace_back(6.0f, float(t), 0.0f);
  }
  for (double a = 0; a < 2 * M_PI; a += 0.05)
    pts.emplace_back(float(4.0 + 0.3 * std::cos(a)), float(1.5 + 0.3 * std::sin(a)), 0.0f);
  return pts;
}

/// The room's points seen from `pose`, in that pose's frame (every third point, no occlusion).
std::vector<Eigen::Vector3f> seenFrom(const std::vector<Eigen::Vector3f>& map, const Pose2D& pose) {
  std::vector<Eigen::Vector3f> out;
  const Pose2D inv = inverse(pose);
  for (std::size_t i = 0; i < map.size(); i += 3) {
    const Pose2D p = compose(inv, Pose2D{map[i].x(), map[i].y(), 0});
    out.emplace_back(float(p.x), float(p.y), 0.0f);
  }
  return out;
}

}  // namespace

TEST(CorrelativeMatcher, FindsAPoseFarOutsideIcpsBasin) {
  const auto map = roomPoints();
  const Pose2D truth{2.0, 2.0, 0.4};
  const auto scan = seenFrom(map, truth);
  CorrelativeParams st;
  st.linear_window = 1.0;
  st.angular_window = 0.4;
  const CorrelativeMatcher matcher(map, st);
  // start 0.7 m and 17 degrees off
  const CorrelativeResult r = matcher.match(scan, {2.5, 1.5, 0.1});
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.pose.x, truth.x, 0.05);
  EXPECT_NEAR(r.pose.y, truth.y, 0.05);
  EXPECT_NEAR(r.pose.theta, truth.theta, 0.02);
  EXPECT_GT(r.score, 0.5);
}

TEST(CorrelativeMatcher, BranchAndBoundScoresLikeTheExhaustiveSearchWithFarFewerNodes) {
  const auto map = roomPoints();
  CorrelativeParams st;
  st.linear_window = 0.6;
  st.angular_window = 0.2;
  const CorrelativeMatcher matcher(map, st);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    const Pose2D truth{3.0 + u(rng), 2.0 + 0.5 * u(rng), u(rng)};
    const Pose2D start{truth.x + 0.5 * u(rng), truth.y + 0.5 * u(rng), truth.theta + 0.15 * u(rng)};
    const auto scan = seenFrom(map, truth);
    const CorrelativeResult bb = matcher.match(scan, start), ex = matcher.matchExhaustive(scan, start);
    ASSERT_TRUE(bb.found && ex.found);
    EXPECT_NEAR(bb.score, ex.score, 1e-9) << "trial " << trial;
    EXPECT_LT(bb.evaluated * 10, ex.evaluated) << "trial " << trial;
  }
}

TEST(CorrelativeMatcher, ReportsNothingBelowTheMinimumScore) {
  const auto map = roomPoints();
  CorrelativeParams st;
  st.min_score = 0.9;
  const CorrelativeMatcher matcher(map, st);
  // a scan of a different room (a 2 m square) cannot reach 0.9 anywhere
  std::vector<Eigen::Vector3f> other;
  for (double t = 0; t <= 2.0; t += 0.02)
    other.emplace_back(float(t), 1.0f, 0.0f), other.emplace_back(1.0f, float(t), 0.0f);
  EXPECT_FALSE(matcher.match(other, {3, 2, 0}).found);
}

TEST(CorrelativeMatcher, ThePriorPicksTheNearestOfEquallyGoodPosesInACorridor) {
  // two long parallel walls: every shift along x scores the same
  std::vector<Eigen::Vector3f> corridor;
  for (double t = -10; t <= 10; t += 0.02)
    corridor.emplace_back(float(t), -1.0f, 0.0f), corridor.emplace_back(float(t), 1.0f, 0.0f);
  std::vector<Eigen::Vector3f> scan;
  for (double t = -3; t <= 3; t += 0.05)
    scan.emplace_back(float(t), -1.0f, 0.0f), scan.emplace_back(float(t), 1.0f, 0.0f);
  CorrelativeParams st;
  st.linear_window = 1.0;
  st.angular_window = 0.1;
  st.translation_sigma = 1.0;
  st.rotation_sigma = 0.3;
  const CorrelativeMatcher matcher(corridor, st);
  const CorrelativeResult bb = matcher.match(scan, {0.3, 0.2, 0.0});
  const CorrelativeResult ex = matcher.matchExhaustive(scan, {0.3, 0.2, 0.0});
  ASSERT_TRUE(bb.found);
  EXPECT_NEAR(bb.pose.x, 0.3, 0.051);  // stays where it started along the corridor ...
  EXPECT_NEAR(bb.pose.y, 0.0, 0.051);  // ... and is pulled onto the walls across it
  EXPECT_NEAR(bb.score, ex.score, 1e-9);
}

namespace {

/// Starts the CLI with `args` (no shell), stdout and stderr to `log`; returns its pid.
pid_t spawnCli(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> all{LANDSCAPE_CLI};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

/// Waits (up to 20 s) until process `pid` catches `sig` (its /proc status lists it under SigCgt):
/// under the sanitizers the CLI takes longer than half a second to load its libraries, and a
/// signal before its handler is installed kills it.
bool catches(pid_t pid, int sig) {
  for (int i = 0; i < 2000; ++i) {
    std::ifstream status("/proc/" + std::to_string(pid) + "/status");
    std::string line;
    while (std::getline(status, line))
      if (line.rfind("SigCgt:", 0) == 0 && (std::stoull(line.substr(7), nullptr, 16) >> (sig - 1) & 1ULL))
        return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

}  // namespace

TEST(SlamCli, SigintStopsWithinASecondAndLeavesNoOutput) {
  for (int sig : {SIGINT, SIGTERM}) {
    landscape::test::TempDir dir;
    const pid_t pid =
        spawnCli({"slam", landscape::test::sharedData("cmu16833/robotdata2.log"), "--out", dir.file("out")},
                 dir.file("log.txt"));
    ASSERT_GT(pid, 0);
    ASSERT_TRUE(catches(pid, sig));
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));  // well into the log (about 8 s of work)
    const auto sent = std::chrono::steady_clock::now();
    ASSERT_EQ(::kill(pid, sig), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
    EXPECT_LT(seconds, 1.0) << "signal " << sig;
    ASSERT_TRUE(WIFEXITED(status)) << "killed instead of a clean stop, signal " << sig;
    EXPECT_EQ(WEXITSTATUS(status), 128 + sig);
    EXPECT_FALSE(std::filesystem::exists(dir.file("out")));  // no file, not even the folder the run created
    std::ifstream log(dir.file("log.txt"));
    const std::string said((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
    EXPECT_NE(said.find("interrupted by"), std::string::npos) << said;
  }
}

// Issue #21, case 7: SIGINT was checked once per scan, so while a reader skipped lines that hold
// no scan (a gigabyte of empty lines) the process ignored it for 24 s.
TEST(SlamCli, SigintStopsAReaderThatSkipsLinesWithoutScans) {
  landscape::test::TempDir dir;
  const std::string log = dir.file("empty_lines.log.gz");
  {
    gzFile gz = gzopen(log.c_str(), "wb1");
    ASSERT_NE(gz, nullptr);
    const std::string block(1 << 20, '\n');
    for (int i = 0; i < 400; ++i)
      ASSERT_EQ(gzwrite(gz, block.data(), static_cast<unsigned>(block.size())),
                static_cast<int>(block.size()));
    gzclose(gz);
  }
  const pid_t pid =
      spawnCli({"classify", log, "--format", "cmu", "--out", dir.file("labels.csv")}, dir.file("log.txt"));
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(catches(pid, SIGINT));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // into the empty lines
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, WNOHANG), 0) << "the run ended before the signal: make the input longer";
  const auto sent = std::chrono::steady_clock::now();
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count(), 1.0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_FALSE(std::filesystem::exists(dir.file("labels.csv")));
}

TEST(SlamCli, TheSameInputGivesByteIdenticalOutputs) {
  landscape::test::TempDir dir;
  const auto sample = landscape::test::sourcePath("data/sample/sample");
  for (const char* run : {"a", "b"}) {
    const auto r = landscape::test::runCli("slam " + sample + ".log --ot --out " + dir.file(run));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  auto bytes = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  for (const char* f : {"labels.csv", "trajectory.tum", "map.bt", "map.ot", "map.pgm", "map.yaml", "map.png",
                        "static_points.pcd"}) {
    const std::string a = bytes(dir.file(std::string("a/") + f)), b = bytes(dir.file(std::string("b/") + f));
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == b) << f << " differs between two runs";
  }
}

// ---- the front end's motion check on real logs ---------------------------------------------
namespace {

/// Slam2D (every return static) over scans [first, last] of a Freiburg benchmark log, scored on
/// the relations that lie within them.
RelationMetrics slamSlice(const std::string& log, std::size_t first, std::size_t last,
                          const SlamParams& params) {
  const auto reader = openLog(landscape::test::sharedData("slam-benchmark/" + log + ".clf.gz"));
  reader->setWarningHandler([](const std::string&) {});
  Slam2D slam(params);
  Scan scan;
  ClassifiedScan c;
  for (std::size_t i = 0; i <= last && reader->next(scan); ++i) {
    if (i < first) continue;
    c.scan = scan;
    c.beam_labels.assign(scan.size(), Label::Invalid);
    for (std::size_t b = 0; b < scan.size(); ++b)
      if (scan.hasReturn(b)) c.beam_labels[b] = Label::Static;
    slam.add(c);
  }
  const Trajectory t = slam.finish();
  EXPECT_EQ(t.size(), last - first + 1);
  std::vector<Relation> inside;
  for (const Relation& r : readRelations(landscape::test::sharedData("slam-benchmark/" + log + ".relations")))
    if (r.t1 >= t.front().t && r.t2 <= t.back().t) inside.push_back(r);
  const RelationMetrics m = evaluateRelations(t, inside);
  EXPECT_GT(m.matched, 10u);
  EXPECT_EQ(m.unmatched, 0u);
  return m;
}

SlamParams oneStepMotionCheck() {
  SlamParams p;
  p.motion_check.span = 1;
  p.motion_check.margin = -1;
  return p;
}

/// A carmen-corrected log with medium odometry drift added (`simulate noise`), and `slam` runs on
/// it scored against the corrected poses, pose i against pose i.
class NoisyCarmenLog {
 public:
  NoisyCarmenLog(const std::string& name, int seed) {
    const std::string log = landscape::test::sharedData("carmen-corrected/" + name + "-corrected.log.gz");
    const auto truth =
        landscape::test::runCli("slam " + log + " --odometry-only --no-png --out " + dir_.file("truth"));
    EXPECT_EQ(truth.exit_code, 0) << truth.err;
    truth_ = readTum(dir_.file("truth/trajectory.tum"));
    const auto noisy = landscape::test::runCli("simulate noise " + log + " --odometry-noise medium --seed " +
                                               std::to_string(seed) + " --out " + dir_.file("noisy.log"));
    EXPECT_EQ(noisy.exit_code, 0) << noisy.err;
  }
  const Trajectory& truth() const { return truth_; }
  /// A file of the test's folder: `run/` holds the last slam() run (`run/summary.json`).
  std::string file(const std::string& name) const { return dir_.file(name); }
  /// `slam` with `options` on the noisy log; its trajectory (one pose per scan, as the truth).
  Trajectory slam(const std::string& options) {
    const auto r = landscape::test::runCli("slam " + dir_.file("noisy.log") + " --no-png " + options +
                                           " --out " + dir_.file("run"));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    Trajectory t = readTum(dir_.file("run/trajectory.tum"));
    EXPECT_EQ(t.size(), truth_.size());
    return t;
  }
  /// ATE (m, after an SE(2) alignment) of a trajectory of this log, pose i against pose i.
  double ate(Trajectory predicted) const {
    if (predicted.size() != truth_.size()) return 1e9;
    Trajectory expected = truth_;
    for (std::size_t i = 0; i < predicted.size(); ++i)
      predicted[i].t = expected[i].t = static_cast<double>(i);
    return evaluateTrajectory(predicted, expected, true).ate_rmse;
  }

 private:
  landscape::test::TempDir dir_;
  Trajectory truth_;
};

}  // namespace

TEST(SlamFrontEnd, AnOdometryWrongForOneStepDoesNotBendACorner) {
  // aces, scans 1836-1842: a 50 deg turn whose odometry is off by 9 deg at scan 1840 alone. The
  // one-step check trusted that step and drew the corner 9 deg short; over five scans the
  // odometry agrees with the match.
  const RelationMetrics one_step = slamSlice("aces", 0, 1900, oneStepMotionCheck());
  EXPECT_GT(one_step.rotation_deg.max, 6.0);
  const RelationMetrics m = slamSlice("aces", 0, 1900, SlamParams{});
  EXPECT_LT(m.rotation_deg.max, 3.0);
  EXPECT_LT(m.translation.mean, 0.05);
}

TEST(SlamBackEnd, EachScanRefinedOntoTheOptimisedKeyframesFitsTheRelationsBetter) {
  // intel, scans 0-3000: a scan's pose from the front end rests on the keyframes before it, as
  // they were then; registered again onto the optimised keyframes around it, after it too
  SlamParams unrefined;
  unrefined.back_end.refine_keyframes = 0;
  const RelationMetrics before = slamSlice("intel", 0, 3000, unrefined);
  const RelationMetrics after = slamSlice("intel", 0, 3000, SlamParams{});
  std::printf("intel 0-3000: relations %.4f -> %.4f m, %.3f -> %.3f deg\n", before.translation.mean,
              after.translation.mean, before.rotation_deg.mean, after.rotation_deg.mean);
  // when written: 0.0167 -> 0.0162 m, 0.231 -> 0.209 deg (the whole log with the filter: 0.0158 ->
  // 0.0144 m)
  EXPECT_LT(after.translation.mean, before.translation.mean);
  EXPECT_LT(after.rotation_deg.mean, 0.95 * before.rotation_deg.mean);
}

TEST(SlamFrontEnd, AMatchThatExplainsTheScanBeatsAWrongOdometry) {
  // fr079, scans 1405-1433: the robot backs up while its odometry says it drives forward. The
  // matches fit the submap (almost every point within 5 cm) where the odometry's poses do not.
  SlamParams no_margin;
  no_margin.motion_check.margin = -1;
  const RelationMetrics trusted_odometry = slamSlice("fr079", 1380, 1460, no_margin);
  EXPECT_GT(trusted_odometry.translation.max, 0.3);
  const RelationMetrics m = slamSlice("fr079", 1380, 1460, SlamParams{});
  EXPECT_LT(m.translation.max, 0.1);
  EXPECT_LT(m.rotation_deg.max, 2.0);
}

TEST(SlamFrontEnd, OnASparseLogTheSpanAdmitsNoDrift) {
  // orebro (carmen-corrected, 1 m a scan) with medium odometry drift: five scans are 5 m of path,
  // whose drift the span must not admit (it did: ATE 0.21 -> 0.64 m). The front end alone, without
  // the filter, so that a change of labels does not move the case (seed 2: 0.69 m with the span
  // unbounded, 0.19 m with the default, both without the support check)
  NoisyCarmenLog orebro("orebro", 2);
  auto ate = [&](const std::string& options) { return orebro.ate(orebro.slam("--no-filter " + options)); };
  // the span alone: the support check (min_share) also keeps this run from breaking (0.13 m).
  // Without the odometry prior (--point-sigma): with it, the support check off breaks this seed
  // with either span (0.64 m, a 50 deg turn at scan 14 that ICP leaves unconverged either way)
  const std::string span_alone = "--point-sigma 0 --motion-check-min-share 0";
  EXPECT_GT(ate(span_alone + " --motion-check-span-path 100"), 0.4);
  EXPECT_LT(ate(span_alone), 0.25);
  EXPECT_LT(ate(""), 0.25);
}

TEST(SlamLoops, ALongPathWithoutAClosureWidensTheLoopSearch) {
  // freiburg-campus with medium drift, seed 3: the first loop closes at scan 710 after 700 m of
  // path, when the drift is past the 4 m cap of the search window; no closure was found there or
  // after it (ATE 4.5 m). Widening the cap by the drift of the path since the last closure finds it
  NoisyCarmenLog campus("freiburg-campus", 3);
  auto ate = [&](const std::string& options) { return campus.ate(campus.slam(options)); };
  // (the front end without its odometry prior, as when this case was found: with it, the drift
  // at scan 710 stays within 4 m on this seed, ATE 0.235 m at the 4 m cap)
  EXPECT_GT(ate("--point-sigma 0 --loop-max-open-window 4"), 1.0);
  EXPECT_LT(ate(""), 0.4);
}

TEST(SlamLoops, ClosuresTheGraphAgreesWithWaitForOneOptimisation) {
  // intel-corrected with medium drift, seed 1, revisits its rooms: most closures agree with the
  // graph, and optimising the whole graph for each makes revisits quadratic in the log's length.
  // With --loop-optimise-chi2 they wait until their summed chi2 passes it.
  NoisyCarmenLog intel("intel", 1);
  struct Run {
    double ate;
    int optimisations, accepted;
  };
  auto run = [&](const std::string& options) {
    const Trajectory t = intel.slam(options);
    const auto summary = nlohmann::json::parse(std::ifstream(intel.file("run/summary.json")));
    return Run{intel.ate(t), summary["loop_closures"]["optimisations"].get<int>(),
               summary["loop_closures"]["accepted"].get<int>()};
  };
  const Run each = run(""), batched = run("--loop-optimise-chi2 16");
  EXPECT_GT(each.accepted, 300);
  EXPECT_LT(2 * batched.optimisations, each.optimisations);
  EXPECT_LT(each.ate, 0.08);
  EXPECT_LT(batched.ate, 0.08);
  // with no budget to speak of, only a closure that would move its keyframe farther than
  // max_correction while others wait optimises the graph (and is searched again from its poses)
  const Run unlimited = run("--loop-optimise-chi2 1e12");
  EXPECT_GT(unlimited.optimisations, 0);
  EXPECT_LT(4 * unlimited.optimisations, each.optimisations);
  EXPECT_LT(unlimited.ate, 0.08);
  std::printf("optimisations: each %d, budget 16 %d, unlimited %d; ATE %.3f %.3f %.3f m\n",
              each.optimisations, batched.optimisations, unlimited.optimisations, each.ate, batched.ate,
              unlimited.ate);
}

TEST(SlamFrontEnd, AMatchTheSubmapBarelySupportsDoesNotOverruleTheOdometry) {
  // orebro with medium drift, seed 3, scan 213: the robot drives 2 m into ground the submap barely
  // covers. The match turns 9 deg too far with 16 % of its points within 5 cm of the submap, and
  // the 3-sigma odometry bound (12.7 deg over 2 m) let it through; the odometry was 0.25 deg off.
  // With the filter, as `slam` runs by default (it had ATE 0.56 m against 0.13 m without it)
  NoisyCarmenLog orebro("orebro", 3);
  struct Run {
    double ate, turn_error_213;  // m; rad, of the step 212 -> 213
  };
  auto run = [&](const std::string& options) {
    const Trajectory t = orebro.slam(options);
    if (t.size() < 214) return Run{1e9, 1e9};
    const double turn = between(t[212].pose, t[213].pose).theta -
                        between(orebro.truth()[212].pose, orebro.truth()[213].pose).theta;
    return Run{orebro.ate(t), std::abs(normalizeAngle(turn))};
  };
  const Run unchecked = run("--motion-check-min-share 0");
  EXPECT_GT(unchecked.turn_error_213, 5 * M_PI / 180);
  EXPECT_GT(unchecked.ate, 0.4);
  const Run checked = run("");
  EXPECT_LT(checked.turn_error_213, 1 * M_PI / 180);
  EXPECT_LT(checked.ate, 0.2);
}
