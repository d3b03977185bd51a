// Real 3D frames: three labelled HDL-64 frames of KITTI 00 (../shared/data/semantickitti-00) in the
// KITTI layout and in the KTH DynamicMap benchmark's layout, whose frames hold world-frame points
// (issue #18). The tests fail, never skip, when the data is missing.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "landscape/core/format.h"
#include "landscape/core/point_index.h"
#include "landscape/io/cloud_io.h"
#include "landscape/io/frame_reader.h"
#include "landscape/io/lidar.h"
#include "test_support.h"

using namespace landscape;
using landscape::test::sharedData;

namespace {

constexpr std::size_t kFrames = 3;
/// The benchmark's extract_semkitti.py drops returns beyond this range (m).
constexpr float kBenchmarkMaxRange = 50.0f;
/// ... and marks the returns within this range (m) moving: the ego vehicle's own (SemanticKITTI
/// leaves them unlabelled, classes 0 and 1).
constexpr float kEgoRadius = 3.0f;

Eigen::Isometry3d framePose(const Frame& f) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = f.cloud.sensor_origin_.head<3>().cast<double>();
  T.linear() = f.cloud.sensor_orientation_.cast<double>().normalized().toRotationMatrix();
  return T;
}

std::vector<Eigen::Vector3f> sensorPoints(const Cloud& cloud) {
  std::vector<Eigen::Vector3f> points;
  points.reserve(cloud.size());
  for (const auto& p : cloud) points.push_back(p.getVector3fMap());
  return points;
}

/// One frame of a reading: its points in the world frame behind a KD-tree, and per point moving or not.
struct WorldFrame {
  std::unique_ptr<IndexedScan> scan;
  std::vector<bool> moving;
};

/// The frames of `folder` as FrameReader gives them; moving from the SemanticKITTI labels (KITTI) or
/// the benchmark's intensity 1 (DynamicMap).
std::vector<WorldFrame> readWorldFrames(const std::string& folder) {
  FrameReader reader(folder);
  std::vector<WorldFrame> frames;
  for (Frame f; reader.next(f);) {
    WorldFrame w;
    if (reader.format() == Format::KittiSequence) {
      char name[32];
      std::snprintf(name, sizeof name, "labels/%06zu.label", f.index);
      for (std::uint32_t l : loadKittiLabels(folder + "/" + name, f.cloud.size()))
        w.moving.push_back(isMovingKittiClass(l));
    } else {
      for (const auto& p : f.cloud) w.moving.push_back(p.intensity > 0.5f);
    }
    w.scan = std::make_unique<IndexedScan>(sensorPoints(f.cloud), framePose(f));
    frames.push_back(std::move(w));
  }
  return frames;
}

/// Distance of `q` to the plane through its `k` nearest points of `scan` (world frame), and whether
/// that plane is vertical (a facade: normal within 20 degrees of horizontal).
std::pair<float, bool> pointToPlane(const IndexedScan& scan, const Eigen::Vector3f& q,
                                    std::vector<int>& near) {
  scan.nearestK(q, 10, near);
  Eigen::Vector3f mean = Eigen::Vector3f::Zero();
  for (int i : near) mean += scan.odometryPoints()[static_cast<std::size_t>(i)];
  mean /= static_cast<float>(near.size());
  Eigen::Matrix3f covariance = Eigen::Matrix3f::Zero();
  for (int i : near) {
    const Eigen::Vector3f d = scan.odometryPoints()[static_cast<std::size_t>(i)] - mean;
    covariance += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> eigen(covariance);
  const Eigen::Vector3f normal = eigen.eigenvectors().col(0);
  return {std::abs(normal.dot(q - mean)), std::abs(normal.z()) < 0.34f};
}

}  // namespace

// The two layouts of the same frames give the same world points and the same labels: every
// DynamicMap point lies within 1 mm of a KITTI point (moved by Tr^-1 P Tr) and carries its label
// (beyond the ego vehicle's 3 m, which the benchmark calls moving),
// and the KITTI points within the benchmark's 50 m are all there. The benchmark's points are
// world-frame, so reading them as sensor-frame (PCL's convention) moves them off by the pose.
TEST(RealKitti, TheKittiAndDynamicMapLayoutsGiveTheSameWorldPointsAndLabels) {
  const std::vector<WorldFrame> kitti = readWorldFrames(sharedData("semantickitti-00/kitti"));
  const std::vector<WorldFrame> benchmark = readWorldFrames(sharedData("semantickitti-00/dynamicmap"));
  ASSERT_EQ(kitti.size(), kFrames);
  ASSERT_EQ(benchmark.size(), kFrames);
  for (std::size_t f = 0; f < kFrames; ++f) {
    const IndexedScan& k = *kitti[f].scan;
    const IndexedScan& b = *benchmark[f].scan;
    EXPECT_LT((k.pose().translation() - b.pose().translation()).norm(), 1e-3) << "frame " << f;
    std::size_t within_range = 0, moving = 0, label_mismatches = 0, far = 0, ego_points = 0, ego_moving = 0;
    for (const Eigen::Vector3f& p : k.sensorPoints()) within_range += p.norm() <= kBenchmarkMaxRange ? 1 : 0;
    for (std::size_t i = 0; i < b.size(); ++i) {
      const int j = k.nearest(b.odometryPoints()[i], 1e-3f);
      if (j < 0) {
        ++far;
        continue;
      }
      moving += benchmark[f].moving[i] ? 1 : 0;
      // the benchmark also calls the ego-vehicle's own returns (unlabelled, within 3 m) moving
      if (k.sensorPoints()[static_cast<std::size_t>(j)].norm() < kEgoRadius) {
        ego_points += 1;
        ego_moving += benchmark[f].moving[i] ? 1 : 0;
        continue;
      }
      label_mismatches += kitti[f].moving[static_cast<std::size_t>(j)] != benchmark[f].moving[i] ? 1 : 0;
    }
    EXPECT_EQ(far, 0u) << "frame " << f << ": DynamicMap points with no KITTI point within 1 mm";
    EXPECT_EQ(label_mismatches, 0u) << "frame " << f;
    EXPECT_GT(ego_points, 20u) << "frame " << f;
    EXPECT_EQ(ego_moving, ego_points) << "frame " << f;
    EXPECT_GT(moving, 50u) << "frame " << f << ": the motorcyclist";
    // the range cut is the benchmark's, to a few points on the 50 m boundary (float rounding)
    EXPECT_NEAR(static_cast<double>(b.size()), static_cast<double>(within_range), 10.0) << "frame " << f;
  }
  // PCL's convention on the benchmark's files moves every point a second time
  FrameReader wrong(sharedData("semantickitti-00/dynamicmap"), Format::Auto, {}, PointsFrame::Sensor);
  Frame f;
  for (std::size_t i = 0; i < kFrames; ++i) ASSERT_TRUE(wrong.next(f));
  const IndexedScan moved_twice(sensorPoints(f.cloud), framePose(f));
  std::size_t found = 0;
  for (std::size_t i = 0; i < moved_twice.size(); i += 100)
    found += kitti.back().scan->nearest(moved_twice.odometryPoints()[i], 1e-3f) >= 0 ? 1 : 0;
  EXPECT_LT(found, moved_twice.size() / 1000) << "sensor-frame reading of world-frame points";
}

// The poses are right: a facade (vertical surface, static) that frame 2 sees lands on frame 0's
// within 5 cm (median point-to-plane distance, 5-30 m from the sensor), where the same points not
// moved by the poses (the car drove 1.4 m) do not.
TEST(RealKitti, AStaticFacadeSeenInEveryFrameLandsOnItself) {
  const std::vector<WorldFrame> frames = readWorldFrames(sharedData("semantickitti-00/kitti"));
  ASSERT_EQ(frames.size(), kFrames);
  const IndexedScan& first = *frames.front().scan;
  const IndexedScan unmoved(frames.front().scan->sensorPoints(), Eigen::Isometry3d::Identity());
  for (std::size_t f = 1; f < kFrames; ++f) {
    const IndexedScan& later = *frames[f].scan;
    std::vector<float> aligned, raw;
    std::vector<int> near;
    for (std::size_t i = 0; i < later.size(); i += 7) {
      const float range = later.sensorPoints()[i].norm();
      if (frames[f].moving[i] || range < 5.0f || range > 30.0f) continue;
      const auto [distance, vertical] = pointToPlane(first, later.odometryPoints()[i], near);
      if (!vertical || later.sensorPoints()[i].z() < 0.0f) continue;  // above the sensor's height: no ground
      aligned.push_back(distance);
      raw.push_back(pointToPlane(unmoved, later.sensorPoints()[i], near).first);
    }
    ASSERT_GT(aligned.size(), 500u) << "frame " << f << ": facade points";
    auto median = [](std::vector<float> v) {
      std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
      return v[v.size() / 2];
    };
    EXPECT_LT(median(aligned), 0.05f) << "frame " << f << " on frame 0";
    EXPECT_GT(median(raw), 0.05f) << "frame " << f << " unmoved";
    std::printf("frame %zu on frame 0: %zu facade points, median point-to-plane %.3f m (unmoved %.3f m)\n", f,
                aligned.size(), median(aligned), median(raw));
  }
}

namespace {
/// A KITTI sequence of the six real frames (three labelled, three not) in `folder`, by symlinks.
void linkSixFrames(const std::string& folder) {
  namespace fs = std::filesystem;
  const std::string kitti = sharedData("semantickitti-00/kitti");
  const std::string more = sharedData("semantickitti-00/kitti-unlabelled");
  fs::create_directories(folder + "/velodyne");
  std::string poses;
  for (int i = 0; i < 6; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.bin", i);
    fs::create_symlink((i < 3 ? kitti + "/velodyne/" : more + "/") + name, folder + "/velodyne/" + name);
  }
  fs::copy_file(kitti + "/calib.txt", folder + "/calib.txt");
  std::ofstream out(folder + "/poses.txt");
  out << std::ifstream(kitti + "/poses.txt").rdbuf()
      << std::ifstream(more + "/poses-000003-000005.txt").rdbuf();
}

nlohmann::json dynamicMapScore(const std::string& output) {
  const auto r =
      landscape::test::runCli("eval dynamic-map " + output + " " +
                              sharedData("semantickitti-00/dynamicmap/gt_cloud.pcd") + " --json -");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}
}  // namespace

// `map --removal combined` with its defaults on six real KITTI frames, scored by `eval dynamic-map`
// against the benchmark layout's gt_cloud.pcd (the motorcyclist and the ego vehicle's returns are
// the 355 dynamic points). On the three frames of the benchmark folder a window holds two other
// frames, fewer than the filter's minimum: it abstains and removes nothing. --benchmark-output
// writes the map where the benchmark's scripts look for it.
TEST(RealKitti, TheCombinedRemovalCleansTheRealFramesAndAbstainsOnTooFew) {
  landscape::test::TempDir dir;
  linkSixFrames(dir.file("six"));
  const auto r =
      landscape::test::runCli("map " + dir.file("six") + " --removal combined --out " + dir.file("out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json six = dynamicMapScore(dir.file("out/static_points.pcd"));
  EXPECT_GT(six["sa"].get<double>(), 97.5) << six;
  EXPECT_GT(six["da"].get<double>(), 95.0) << six;
  EXPECT_GT(six["aa"].get<double>(), 97.0) << six;
  EXPECT_TRUE(std::filesystem::exists(dir.file("out/map.png")));
  // the benchmark's own three frames (pcd/ linked, so that nothing is written into the data)
  std::filesystem::create_directories(dir.file("three/pcd"));
  for (const char* name : {"000000.pcd", "000001.pcd", "000002.pcd"})
    std::filesystem::create_symlink(sharedData(std::string("semantickitti-00/dynamicmap/pcd/") + name),
                                    dir.file(std::string("three/pcd/") + name));
  const auto three = landscape::test::runCli(
      "map " + dir.file("three") + " --removal landscape --benchmark-output --out " + dir.file("out3"));
  ASSERT_EQ(three.exit_code, 0) << three.err;
  std::ifstream summary(dir.file("out3/map.json"));
  EXPECT_EQ(nlohmann::json::parse(summary)["filter_dynamic_points"].get<std::size_t>(), 0u)
      << "too few frames";
  const nlohmann::json benchmark = dynamicMapScore(dir.file("three/landscape_output.pcd"));
  EXPECT_GT(benchmark["sa"].get<double>(), 99.9) << benchmark;
  // --benchmark-output needs the benchmark's layout
  const auto kitti =
      landscape::test::runCli("map " + dir.file("six") + " --benchmark-output --out " + dir.file("o4"));
  EXPECT_EQ(kitti.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir.file("six/landscape_output.pcd")));
}

// The LiDAR is read from a frame: an HDL-64E (64 lasers from -24.9 to +2 deg, about 2080 columns
// at 10 Hz) from the real KITTI frame, the simulator's 32 x 1024 over -25..+15 deg exactly. The
// KITTI rings come from the files' order (their elevations are smeared: a tilted mount, lasers
// off the centre), their elevations are the returns' seen from the origin: within 1.5 deg of the
// datasheet's laser angles (measured: 65 rings, 2010 columns, -23.54 to 2.50 deg).
TEST(RealKitti, TheLidarBeamsAreDetectedFromAFrame) {
  const LidarBeams hdl64 =
      detectLidarBeams(loadKittiCloud(sharedData("semantickitti-00/kitti/velodyne/000000.bin")));
  std::printf("HDL-64 frame: %zu rings, %zu columns, elevation %.2f to %.2f deg\n", hdl64.rings,
              hdl64.columns, hdl64.elevation_min * 180.0 / M_PI, hdl64.elevation_max * 180.0 / M_PI);
  EXPECT_NEAR(static_cast<double>(hdl64.rings), 64.0, 2.0);
  EXPECT_NEAR(static_cast<double>(hdl64.columns), 2080.0, 150.0);
  EXPECT_NEAR(hdl64.elevation_min * 180.0 / M_PI, -24.9, 1.5);
  EXPECT_NEAR(hdl64.elevation_max * 180.0 / M_PI, 2.0, 1.5);
  landscape::test::TempDir dir;
  ASSERT_EQ(
      landscape::test::runCli("simulate lidar --scene street --frames 1 --out " + dir.file("s")).exit_code,
      0);
  FrameReader reader(dir.file("s"));
  Frame f;
  ASSERT_TRUE(reader.next(f));
  const LidarBeams simulated = detectLidarBeams(f.cloud);
  EXPECT_EQ(simulated.rings, 32u);
  EXPECT_NEAR(static_cast<double>(simulated.columns), 1024.0, 2.0);
  EXPECT_NEAR(simulated.elevation_min * 180.0 / M_PI, -25.0, 0.05);
  EXPECT_NEAR(simulated.elevation_max * 180.0 / M_PI, 15.0, 0.05);
  // a cloud that no spinning LiDAR drew: no range image
  Cloud blob;
  for (std::uint64_t i = 0; i < 5000; ++i) {
    BeamPoint p;
    p.x = 5.0f + 0.001f * static_cast<float>((i * 7919) % 1000);
    p.y = 0.002f * static_cast<float>((i * 104729) % 1000);
    p.z = 0.003f * static_cast<float>((i * 1299709) % 1000);
    blob.push_back(p);
  }
  EXPECT_EQ(detectLidarBeams(blob).rings, 0u);
}

// `convert --dynamicmap` writes the benchmark's layout from the KITTI one: every point of the
// benchmark's own frames lies within 1 mm of a converted point, with the same LiDAR pose.
TEST(RealKitti, ConvertWritesTheBenchmarkLayoutFromTheKittiOne) {
  landscape::test::TempDir dir;
  const auto r = landscape::test::runCli("convert " + sharedData("semantickitti-00/kitti") +
                                         " --dynamicmap --out " + dir.file("dm"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(detectFormat(dir.file("dm")), Format::DynamicMap);
  const std::vector<WorldFrame> converted = readWorldFrames(dir.file("dm"));
  const std::vector<WorldFrame> benchmark = readWorldFrames(sharedData("semantickitti-00/dynamicmap"));
  ASSERT_EQ(converted.size(), kFrames);
  for (std::size_t f = 0; f < kFrames; ++f) {
    const IndexedScan& c = *converted[f].scan;
    const IndexedScan& b = *benchmark[f].scan;
    EXPECT_LT((c.pose().translation() - b.pose().translation()).norm(), 1e-3) << "frame " << f;
    std::size_t far = 0;
    for (const Eigen::Vector3f& p : b.odometryPoints()) far += c.nearest(p, 1e-3f) < 0 ? 1 : 0;
    EXPECT_EQ(far, 0u) << "frame " << f;
    EXPECT_GE(c.size(), b.size()) << "frame " << f << ": the benchmark drops the returns beyond 50 m";
  }
}
