// The 3D LiDAR simulator: files in the DynamicMap and KITTI layouts, geometry, labels,
// determinism; and the OctoMap removal baseline scored on it with the benchmark's metrics.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "landscape/core/error.h"
#include "landscape/io/cloud_io.h"
#include "landscape/io/frame_reader.h"
#include "landscape/map/occupancy_map.h"
#include "landscape/sim/simulation3d.h"
#include "test_support.h"

using namespace landscape;
using landscape::test::runCli;
using landscape::test::TempDir;
namespace fs = std::filesystem;

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

sim3d::SceneParams smallStreet() {
  sim3d::SceneParams s = sim3d::namedScene("street");
  s.frames = 12;
  s.lidar.rings = 16;
  s.lidar.columns = 512;
  return s;
}
}  // namespace

TEST(Lidar3D, GroundPointsLieOnTheGroundAndMoversAreLabelledDynamic) {
  sim3d::LidarSimulator simulator(smallStreet());
  sim3d::SimFrame frame;
  std::size_t frames = 0, ground = 0, dynamic = 0, points = 0;
  while (simulator.next(frame)) {
    ++frames;
    ASSERT_EQ(frame.semantic.size(), frame.cloud.size());
    const Eigen::Isometry3f T = frame.pose.cast<float>();
    for (std::size_t i = 0; i < frame.cloud.size(); ++i) {
      const auto& p = frame.cloud[i];
      const Eigen::Vector3f w = T * Eigen::Vector3f(p.x, p.y, p.z);
      const double range = Eigen::Vector3f(p.x, p.y, p.z).norm();
      EXPECT_GE(range, 0.45);
      EXPECT_LE(range, 80.1);
      if (frame.semantic[i] == sim3d::Semantic::Road) {
        ++ground;
        EXPECT_NEAR(w.z(), 0.0, 0.06) << "a ground point off the ground";
      }
      const bool moving = frame.semantic[i] == sim3d::Semantic::MovingCar ||
                          frame.semantic[i] == sim3d::Semantic::MovingPerson;
      EXPECT_EQ(frame.dynamic[i] != 0, moving);
      if (moving) {
        EXPECT_LE(w.z(), 1.8f);  // people 1.75 m, cars 1.5 m tall
      }
      dynamic += frame.dynamic[i];
    }
    points += frame.cloud.size();
  }
  EXPECT_EQ(frames, 12u);
  EXPECT_GT(ground, points / 5);
  EXPECT_GT(dynamic, 100u);
  EXPECT_LT(dynamic, points / 2);
}

TEST(Lidar3D, WritesTheDynamicMapAndKittiLayoutsTheSameWayTwice) {
  TempDir dir;
  const auto r = runCli("simulate lidar --scene street --frames 12 --rings 16 --columns 512 --kitti --out " +
                        dir.file("a"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream js(dir.file("a/scene.json"));
  const auto j = nlohmann::json::parse(js);
  EXPECT_EQ(j["frames"], 12);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.file("a/pcd")), fs::directory_iterator()), 12);
  // the reader takes the folder as a DynamicMap sequence, poses from VIEWPOINT
  FrameReader reader(dir.file("a"));
  EXPECT_EQ(reader.format(), Format::DynamicMap);
  Frame frame;
  std::size_t points = 0;
  while (reader.next(frame)) points += frame.cloud.size();
  EXPECT_EQ(points, j["points"].get<std::size_t>());
  // KITTI: 16 bytes a point, one label a point, the moving classes on exactly the dynamic points
  const Cloud bin = loadKittiCloud(dir.file("a/velodyne/000003.bin"));
  const auto labels = loadKittiLabels(dir.file("a/labels/000003.label"), bin.size());
  std::size_t moving = 0;
  for (auto l : labels) moving += isMovingKittiClass(l) ? 1 : 0;
  const Cloud pcd = loadCloud(dir.file("a/pcd/000003.pcd"));
  EXPECT_EQ(pcd.size(), bin.size());
  EXPECT_GT(moving, 0u);
  // the ground truth map: intensity 1 on dynamic points only
  bool has_intensity = false;
  const Cloud gt = loadCloud(dir.file("a/gt_cloud.pcd"), Format::Auto, &has_intensity);
  EXPECT_TRUE(has_intensity);
  std::size_t gt_dynamic = 0;
  for (const auto& p : gt) gt_dynamic += p.intensity > 0.5f ? 1 : 0;
  EXPECT_EQ(gt_dynamic, j["gt_dynamic_points"].get<std::size_t>());
  // the same seed: the same bytes
  ASSERT_EQ(
      runCli("simulate lidar --scene street --frames 12 --rings 16 --columns 512 --out " + dir.file("b"))
          .exit_code,
      0);
  EXPECT_EQ(slurp(dir.file("a/pcd/000007.pcd")), slurp(dir.file("b/pcd/000007.pcd")));
  EXPECT_EQ(slurp(dir.file("a/gt_cloud.pcd")), slurp(dir.file("b/gt_cloud.pcd")));
}

namespace {
Eigen::Isometry3d framePose(const Frame& f) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = f.cloud.sensor_origin_.head<3>().cast<double>();
  T.linear() = f.cloud.sensor_orientation_.cast<double>().toRotationMatrix();
  return T;
}
void writeText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }
}  // namespace

// The same simulated frames read as a KITTI sequence (velodyne/*.bin, poses.txt) and as a folder
// of PCD clouds with trajectory.tum give the DynamicMap reading's points (its world-frame points
// moved into the sensor frame) and poses; KITTI's
// calib.txt moves the camera poses into the LiDAR frame (Tr^-1 P Tr).
TEST(Lidar3D, KittiSequencesAndCloudFoldersReadAsTheDynamicMapLayout) {
  TempDir dir;
  ASSERT_EQ(runCli("simulate lidar --scene street --frames 4 --rings 8 --columns 256 --kitti --out " +
                   dir.file("a"))
                .exit_code,
            0);
  fs::create_directories(dir.file("kitti"));
  fs::create_directory_symlink(fs::absolute(dir.file("a/velodyne")), dir.file("kitti/velodyne"));
  fs::copy_file(dir.file("a/poses.txt"), dir.file("kitti/poses.txt"));
  fs::create_directories(dir.file("clouds"));
  std::vector<Frame> reference;
  FrameReader dynamic_map(dir.file("a"));
  std::string tum;
  for (Frame f; dynamic_map.next(f);) {
    const Eigen::Isometry3d T = framePose(f);
    const Eigen::Quaterniond q(T.linear());
    char line[256];
    std::snprintf(line, sizeof line, "%zu.5 %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", f.index,
                  T.translation().x(), T.translation().y(), T.translation().z(), q.x(), q.y(), q.z(), q.w());
    tum += line;
    reference.push_back(f);
  }
  ASSERT_EQ(reference.size(), 4u);
  writeText(dir.file("clouds/trajectory.tum"), tum);
  for (std::size_t i = 0; i < reference.size(); ++i) {  // a cloud folder holds sensor-frame clouds
    char to[32];
    std::snprintf(to, sizeof to, "scan_%02zu.pcd", i);
    savePcdAtomic(dir.file(std::string("clouds/") + to), reference[i].cloud);
  }
  for (const std::string folder : {"kitti", "clouds"}) {
    FrameReader reader(dir.file(folder));
    EXPECT_EQ(reader.format(), folder == "kitti" ? Format::KittiSequence : Format::CloudFolder);
    EXPECT_EQ(reader.knownFrameCount(), 4u);
    std::size_t n = 0;
    for (Frame f; reader.next(f); ++n) {
      ASSERT_LT(n, reference.size());
      ASSERT_EQ(f.cloud.size(), reference[n].cloud.size()) << folder;
      // the DynamicMap frames hold world-frame points: read back into the sensor frame to float rounding
      EXPECT_NEAR(f.cloud[7].x, reference[n].cloud[7].x, 1e-4);
      EXPECT_NEAR(f.cloud[7].z, reference[n].cloud[7].z, 1e-4);
      EXPECT_TRUE(framePose(f).isApprox(framePose(reference[n]), 1e-5)) << folder << " frame " << n;
      if (folder == "clouds") {
        EXPECT_DOUBLE_EQ(f.timestamp, static_cast<double>(n) + 0.5) << "the TUM stamps";
      }
    }
    EXPECT_EQ(n, 4u);
  }
  // calib.txt: poses.txt holds camera poses P; the LiDAR's are Tr^-1 P Tr
  writeText(dir.file("kitti/calib.txt"), "P0: 1 0 0 0 0 1 0 0 0 0 1 0\nTr: 0 -1 0 0 0 0 -1 0 1 0 0 0.5\n");
  std::string camera_poses;
  for (int i = 0; i < 4; ++i) camera_poses += "1 0 0 " + std::to_string(i) + " 0 1 0 0 0 0 1 0\n";
  writeText(dir.file("kitti/poses.txt"), camera_poses);
  FrameReader calibrated(dir.file("kitti"));
  Frame f;
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(calibrated.next(f));
  // the camera moved 3 m along its x: the LiDAR (camera x = -LiDAR y) 3 m along -y
  EXPECT_TRUE(framePose(f).translation().isApprox(Eigen::Vector3d(0, -3, 0), 1e-6))
      << framePose(f).translation().transpose();
}

// Bad sequence folders: one error naming the file (and line) and the problem.
TEST(Lidar3D, ABadKittiPosesFileOrAShortTrajectoryIsAnInputError) {
  TempDir dir;
  ASSERT_EQ(runCli("simulate lidar --scene street --frames 3 --rings 8 --columns 256 --kitti --out " +
                   dir.file("a"))
                .exit_code,
            0);
  writeText(dir.file("a/poses.txt"),
            "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1\n1 0 0 0 0 1 0 0 0 0 1 0\n");
  try {
    FrameReader reader(dir.file("a"), Format::KittiSequence);
    ADD_FAILURE() << "accepted a pose line of 11 numbers";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("poses.txt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(":2"), std::string::npos) << e.what();
  }
  fs::create_directories(dir.file("clouds"));
  fs::create_symlink(fs::absolute(dir.file("a/pcd/000000.pcd")), dir.file("clouds/a.pcd"));
  fs::create_symlink(fs::absolute(dir.file("a/pcd/000001.pcd")), dir.file("clouds/b.pcd"));
  writeText(dir.file("clouds/trajectory.tum"), "0 0 0 0 0 0 0 1\n");
  const auto r = runCli("slam " + dir.file("clouds") + " --out " + dir.file("out"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("1 poses for 2 clouds"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.file("out")));
}

// The three removals of `landscape map SEQUENCE` on the simulated street, scored as the DynamicMap
// benchmark does (a map that keeps everything scores DA ~0, one that removes everything SA 0):
// the benchmark's OctoMap baseline removes about half the movers' points and erodes the static
// map; the landscape filter keeps the static map; the two combined beat the baseline on AA.
// (With 32 rings and 60 frames: docs/results-3d.md.)
TEST(Lidar3D, TheFilterKeepsTheStaticPointsAndTheCombinationRemovesMoreThanTheOctoMapBaseline) {
  TempDir dir;
  ASSERT_EQ(
      runCli("simulate lidar --scene street --frames 20 --rings 16 --columns 512 --out " + dir.file("seq"))
          .exit_code,
      0);
  auto score = [&](const std::string& removal, const std::string& options = "") {
    const std::string out = dir.file("map-" + removal + (options.empty() ? "" : "-options"));
    const auto m = runCli("map " + dir.file("seq") + " --removal " + removal +
                          " --rings 16 --columns 512 --resolution 0.1 --out " + out + " " + options);
    EXPECT_EQ(m.exit_code, 0) << m.err;
    const auto summary = nlohmann::json::parse(slurp(out + "/map.json"));
    EXPECT_EQ(summary["removal"], removal);
    // OctoMap's pass-through probability, the combined removal's own, or --prob-miss when given
    double prob_miss = removal == "combined" ? kCombinedProbMiss : MapParams{}.prob_miss;
    if (!options.empty()) prob_miss = 0.4;  // the only option passed below
    EXPECT_DOUBLE_EQ(summary["prob_miss"].get<double>(), prob_miss);
    const auto e = runCli("eval dynamic-map " + out + "/static_points.pcd " + dir.file("seq/gt_cloud.pcd") +
                          " --json -");
    EXPECT_EQ(e.exit_code, 0) << e.err;
    return nlohmann::json::parse(e.out);
  };
  // measured: octomap SA 84.90 DA 52.85 AA 66.98; landscape SA 99.86 DA 46.66;
  // combined SA 97.03 DA 71.13 AA 83.08 (--prob-miss 0.4: SA 99.16 DA 58.05 AA 75.87)
  const auto octomap = score("octomap"), landscape = score("landscape"), combined = score("combined");
  EXPECT_GT(octomap["dynamic_points"].get<int>(), 1000);
  EXPECT_GT(octomap["sa"].get<double>(), 80.0) << octomap;
  EXPECT_GT(octomap["da"].get<double>(), 45.0) << octomap;
  EXPECT_GT(landscape["sa"].get<double>(), 99.5) << landscape;
  EXPECT_GT(landscape["da"].get<double>(), 35.0) << landscape;
  EXPECT_GT(combined["sa"].get<double>(), 97.0) << combined;
  EXPECT_GT(combined["aa"].get<double>(), octomap["aa"].get<double>() + 5.0) << combined;
  // OctoMap's own pass-through probability clears fewer of the movers the filter could not track
  const auto combined_04 = score("combined", "--prob-miss 0.4");
  std::printf("combined SA %.2f DA %.2f AA %.2f; --prob-miss 0.4: SA %.2f DA %.2f AA %.2f\n",
              combined["sa"].get<double>(), combined["da"].get<double>(), combined["aa"].get<double>(),
              combined_04["sa"].get<double>(), combined_04["da"].get<double>(),
              combined_04["aa"].get<double>());
  EXPECT_GT(combined["da"].get<double>(), combined_04["da"].get<double>()) << combined << combined_04;
}

// `landscape slam` on a 3D sequence whose frames carry drifting odometry (VIEWPOINT): the
// frame-to-submap registration of the static points must undo most of the drift.
TEST(Lidar3D, SlamOnASequenceCorrectsTheOdometryDrift) {
  TempDir dir;
  ASSERT_EQ(runCli("simulate lidar --scene street --frames 30 --rings 16 --columns 1024 --drift-yaw 0.01 "
                   "--drift-scale 0.02 --out " +
                   dir.file("seq"))
                .exit_code,
            0);
  const auto slam =
      runCli("slam " + dir.file("seq") + " --rings 16 --resolution 0.2 --out " + dir.file("slam"));
  ASSERT_EQ(slam.exit_code, 0) << slam.err;
  const auto odometry = runCli("slam " + dir.file("seq") +
                               " --odometry-only --no-filter --resolution 0.2 --out " + dir.file("odometry"));
  ASSERT_EQ(odometry.exit_code, 0) << odometry.err;
  auto ate = [&](const std::string& run) {
    const auto e = runCli("eval traj " + dir.file(run + "/trajectory.tum") + " " +
                          dir.file("seq/trajectory.tum") + " --json -");
    EXPECT_EQ(e.exit_code, 0) << e.err;
    const auto j = nlohmann::json::parse(e.out);
    EXPECT_EQ(j["matched"], 30);
    return j["ate_rmse_m"].get<double>();
  };
  // measured: odometry 0.037 m, slam 0.010 m
  const double odometry_ate = ate("odometry"), slam_ate = ate("slam");
  EXPECT_GT(odometry_ate, 0.03) << "the drift must be there to correct";
  EXPECT_LT(slam_ate, 0.02);
  EXPECT_LT(slam_ate, odometry_ate / 2.0);
  const auto summary = nlohmann::json::parse(slurp(dir.file("slam/summary.json")));
  EXPECT_EQ(summary["frames"], 30);
  EXPECT_GT(summary["keyframes"].get<int>(), 1);
  EXPECT_GT(summary["dynamic_points"].get<int>(), 0);
  EXPECT_TRUE(fs::exists(dir.file("slam/map.bt")));
  EXPECT_TRUE(fs::exists(dir.file("slam/static_points.pcd")));
}
