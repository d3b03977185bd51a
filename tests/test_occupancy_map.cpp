// OctoMap insertion (three modes, one map), projection, file round trips, `landscape map`.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <unordered_map>

#include "landscape/core/error.h"
#include "landscape/core/flat_key_map.h"
#include "landscape/core/labels.h"
#include "landscape/core/trajectory.h"
#include "landscape/eval/evaluation.h"
#include "landscape/io/cloud_io.h"
#include "landscape/io/log_reader.h"
#include "landscape/map/occupancy_map.h"
#include "landscape/pipeline/map_products.h"
#include "landscape/sim/simulation3d.h"
#include "test_support.h"

using namespace landscape;

namespace {

/// The bundled sample (simulated): its scans, true trajectory and true labels.
struct Sample {
  std::vector<Scan> scans;
  Trajectory truth;
  std::vector<std::vector<Label>> labels;
};

const Sample& sample() {
  static const Sample s = [] {
    Sample out;
    const std::string base = landscape::test::sourcePath("data/sample/sample");
    auto reader = openLog(base + ".log", Format::Auto);
    Scan scan;
    while (reader->next(scan)) out.scans.push_back(scan);
    out.truth = readTum(base + ".tum");
    out.labels.assign(out.scans.size(), {});
    for (const LabelRow& r : readLabels(base + ".labels.csv")) {
      auto& v = out.labels[r.scan];
      if (v.size() <= r.beam) v.resize(r.beam + 1);
      v[r.beam] = r.label;
    }
    return out;
  }();
  return s;
}

std::unordered_map<octomap::OcTreeKey, float, octomap::OcTreeKey::KeyHash> buildSample(MapInsertion mode,
                                                                                       std::size_t scans) {
  MapParams settings;
  settings.insertion = mode;
  settings.max_range = 8.0;  // some returns beyond it: the max-range rule is exercised too
  OccupancyMapBuilder builder(settings);
  const Sample& s = sample();
  for (std::size_t i = 0; i < scans; ++i) insertScan(builder, s.scans[i], s.truth[i].pose, &s.labels[i]);
  return leafLogOdds(builder.tree());
}

}  // namespace

TEST(OccupancyMap, PlainLazyAndBatchedInsertionGiveTheSameLeaves) {
  const auto plain = buildSample(MapInsertion::Plain, 120);
  const auto lazy = buildSample(MapInsertion::Lazy, 120);
  const auto batched = buildSample(MapInsertion::Batched, 120);
  ASSERT_GT(plain.size(), 10000u);
  EXPECT_EQ(plain.size(), lazy.size());
  EXPECT_EQ(plain.size(), batched.size());
  std::size_t differ_lazy = 0, differ_batched = 0, clamped = 0;
  for (const auto& [key, value] : plain) {
    const auto l = lazy.find(key), b = batched.find(key);
    if (l == lazy.end() || l->second != value) ++differ_lazy;
    if (b == batched.end() || b->second != value) ++differ_batched;
    if (value >= octomap::logodds(0.971f) - 1e-6f) ++clamped;
  }
  EXPECT_EQ(differ_lazy, 0u);
  EXPECT_EQ(differ_batched, 0u);
  EXPECT_GT(clamped, 100u);  // the clamping path is exercised
}

// The batched insertion's bricks and its own ray traversal against OctoMap's insertPointCloud
// on 3D frames: rays in every direction (up, down, both signs of every axis), a max range.
TEST(OccupancyMap, BatchedInsertionOf3DFramesGivesOctoMapsLeaves) {
  sim3d::SceneParams scene = sim3d::namedScene("street");
  scene.frames = 3;
  scene.lidar.rings = 16;
  scene.lidar.columns = 256;
  auto build = [&](MapInsertion mode) {
    MapParams settings;
    settings.insertion = mode;
    settings.resolution = 0.2;
    settings.max_range = 30.0;
    OccupancyMapBuilder builder(settings);
    sim3d::LidarSimulator simulator(scene);
    sim3d::SimFrame frame;
    while (simulator.next(frame)) {
      const Eigen::Affine3f pose = frame.pose.cast<float>();
      std::vector<Eigen::Vector3f> hits;
      for (const auto& p : frame.cloud) hits.push_back(pose * p.getVector3fMap());
      builder.insert(hits, {}, pose.translation());
    }
    return leafLogOdds(builder.tree());
  };
  const auto plain = build(MapInsertion::Plain), batched = build(MapInsertion::Batched);
  ASSERT_GT(plain.size(), 100000u);
  EXPECT_EQ(plain.size(), batched.size());
  std::size_t differ = 0, occupied = 0;
  for (const auto& [key, value] : plain) {
    const auto b = batched.find(key);
    if (b == batched.end() || b->second != value) ++differ;
    occupied += value > 0 ? 1 : 0;
  }
  EXPECT_EQ(differ, 0u);
  EXPECT_GT(occupied, 1000u);
}

// The batched flush prunes each brick as it moves it into the tree (the unpruned tree and the
// bricks together were a 3D run's peak memory); the tree must end pruned as OctoMap prunes it.
// OcTree::prune stops at the first level with nothing to prune, which after the bricks' own
// pruning is the lowest: it left 861 more leaves on a 30-frame street. Here a wall's dense rays
// clear a wedge that one pass-through clamps free, so blocks above the bricks collapse too.
TEST(OccupancyMap, TheBatchedMapIsPrunedAsOctoMapPrunesIt) {
  std::vector<Eigen::Vector3f> wall;
  for (float y = -6.0f; y <= 6.0f; y += 0.05f)
    for (float z = -6.0f; z <= 6.0f; z += 0.05f) wall.emplace_back(12.0f, y, z);
  auto build = [&](MapInsertion mode) {
    MapParams settings;
    settings.insertion = mode;
    settings.resolution = 0.2;
    settings.clamping_min = settings.prob_miss;  // one pass-through clamps
    auto builder = std::make_unique<OccupancyMapBuilder>(settings);
    builder->insert(wall, {}, Eigen::Vector3f::Zero());
    return builder;  // tree() flushes
  };
  const auto plain = build(MapInsertion::Plain), batched = build(MapInsertion::Batched);
  const std::size_t leaves = plain->tree().getNumLeafNodes();
  EXPECT_EQ(batched->tree().getNumLeafNodes(), leaves);
  EXPECT_EQ(batched->tree().size(), plain->tree().size());
  // the pruning reached above the bricks (8 leaves a side): some leaf spans 16 or more
  std::size_t above_bricks = 0;
  const unsigned depth = batched->tree().getTreeDepth();
  for (auto it = batched->tree().begin_leafs(), end = batched->tree().end_leafs(); it != end; ++it)
    above_bricks += it.getDepth() + 4 <= depth ? 1 : 0;
  EXPECT_GT(above_bricks, 0u);
  EXPECT_EQ(leafLogOdds(batched->tree()), leafLogOdds(plain->tree()));
}

TEST(OccupancyMap, AWallInFrontOfTheSensorIsOccupiedAndTheSpaceBeforeItFree) {
  MapParams settings;
  settings.resolution = 0.1;
  settings.clearing_range = 3.0;
  OccupancyMapBuilder builder(settings);
  // returns on a wall x = 2 for y in [-1, 1]; beams to y > 1 have no return
  std::vector<Eigen::Vector3f> hits, clear;
  for (double y = -1.0; y <= 1.0; y += 0.02) hits.emplace_back(2.0f, float(y), 0.0f);
  for (double a = 0.6; a < 1.5; a += 0.05) clear.emplace_back(float(std::cos(a)), float(std::sin(a)), 0.0f);
  builder.insert(hits, clear, Eigen::Vector3f::Zero());
  const octomap::OcTree& tree = builder.tree();
  auto at = [&](double x, double y) { return tree.search(x, y, 0.0); };
  ASSERT_NE(at(2.02, 0.0), nullptr);
  EXPECT_TRUE(tree.isNodeOccupied(at(2.02, 0.0)));
  ASSERT_NE(at(1.0, 0.0), nullptr);
  EXPECT_FALSE(tree.isNodeOccupied(at(1.0, 0.0)));
  // along a no-return beam (angle 1.0): free up to the clearing range, unknown beyond
  ASSERT_NE(at(2.5 * std::cos(1.0), 2.5 * std::sin(1.0)), nullptr);
  EXPECT_FALSE(tree.isNodeOccupied(at(2.5 * std::cos(1.0), 2.5 * std::sin(1.0))));
  EXPECT_EQ(at(3.5 * std::cos(1.0), 3.5 * std::sin(1.0)), nullptr);
  // behind the wall: never seen
  EXPECT_EQ(at(2.5, 0.0), nullptr);

  const OccupancyGrid g = projectTo2D(tree, -0.05, 0.05);
  const Eigen::Vector2i wall = g.cellOf({2.02, 0.0}), before = g.cellOf({1.0, 0.0}),
                        behind = g.cellOf({2.5, 0.0});
  ASSERT_TRUE(g.inside(wall.x(), wall.y()));
  EXPECT_GT(g.at(wall.x(), wall.y()), 0.5f);
  EXPECT_LT(g.at(before.x(), before.y()), 0.5f);
  EXPECT_GE(g.at(before.x(), before.y()), 0.0f);
  if (g.inside(behind.x(), behind.y())) {
    EXPECT_EQ(g.at(behind.x(), behind.y()), OccupancyGrid::kUnknown);
  }
}

// occupiedNear: a point is near an occupied cell when that cell is its own or one of the 26
// around it, not when it lies two cells away (0.1 m cells, one return cast along x).
TEST(OccupancyMap, OccupiedNearReachesTheNeighbouringCellsOnly) {
  MapParams settings;
  settings.resolution = 0.1;
  OccupancyMapBuilder builder(settings);
  builder.insert({Eigen::Vector3f(2.05f, 0.05f, 0.05f)}, {}, Eigen::Vector3f(0.05f, 0.05f, 0.05f));
  const octomap::OcTree& tree = builder.tree();
  EXPECT_TRUE(occupiedNear(tree, {2.01f, 0.09f, 0.01f}));
  EXPECT_TRUE(occupiedNear(tree, {2.15f, 0.15f, -0.05f})) << "a corner neighbour";
  EXPECT_TRUE(occupiedNear(tree, {1.95f, 0.05f, 0.05f})) << "the free cell before the hit";
  EXPECT_FALSE(occupiedNear(tree, {1.85f, 0.05f, 0.05f})) << "two cells before the hit";
  EXPECT_FALSE(occupiedNear(tree, {2.05f, 0.25f, 0.05f})) << "two cells aside";
  EXPECT_FALSE(occupiedNear(tree, {1.85f, 0.05f, 0.05f}, 0));
  EXPECT_FALSE(occupiedNear(tree, {1.95f, 0.05f, 0.05f}, 0))
      << "without the neighbourhood: its own cell only";
  EXPECT_TRUE(occupiedNear(tree, {1.85f, 0.05f, 0.05f}, 2));
}

TEST(OccupancyMap, BtAndOtRoundTrip) {
  MapParams settings;
  OccupancyMapBuilder builder(settings);
  const Sample& s = sample();
  for (std::size_t i = 0; i < 60; ++i) insertScan(builder, s.scans[i], s.truth[i].pose, &s.labels[i]);
  const octomap::OcTree& tree = builder.tree();
  landscape::test::TempDir dir;
  writeOctree(tree, dir.file("m.bt"));
  writeOctree(tree, dir.file("m.ot"));
  const auto ot = readOctree(dir.file("m.ot"));
  const auto bt = readOctree(dir.file("m.bt"));
  EXPECT_EQ(leafLogOdds(*ot), leafLogOdds(tree));  // .ot keeps the probabilities exactly
  // .bt keeps the most likely state of every leaf
  const auto original = leafLogOdds(tree), binary = leafLogOdds(*bt);
  ASSERT_EQ(original.size(), binary.size());
  for (const auto& [key, value] : original) {
    const auto it = binary.find(key);
    ASSERT_NE(it, binary.end());
    EXPECT_EQ(value > tree.getOccupancyThresLog(), it->second > bt->getOccupancyThresLog());
  }
  EXPECT_DOUBLE_EQ(bt->getResolution(), tree.getResolution());
}

TEST(OccupancyMap, ReadsTheSharedGeb079Map) {
  const auto tree = readOctree(landscape::test::sharedData("octomap/geb079.bt"));
  EXPECT_GT(tree->getNumLeafNodes(), 10000u);
  std::size_t occupied = 0;
  for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it)
    occupied += tree->isNodeOccupied(*it);
  EXPECT_GT(occupied, 1000u);
  EXPECT_GT(tree->getResolution(), 0.0);
}

TEST(OccupancyMap, NotAnOctreeIsAnInputError) {
  landscape::test::TempDir dir;
  const std::string bad = dir.write("bad.bt", "this is not an octree\n");
  EXPECT_THROW(readOctree(bad), InputError);
  EXPECT_THROW(readOctree(dir.write("bad.ot", "# Octomap OcTree file\nid NoSuchTree\n")), InputError);
}

TEST(MapCli, WritesEveryProductAndTheMapMatchesTheTruth) {
  landscape::test::TempDir dir;
  const std::string base = landscape::test::sourcePath("data/sample/sample");
  const auto r = landscape::test::runCli("map " + base + ".log --trajectory " + base + ".tum --labels " +
                                         base + ".labels.csv --ot --out " + dir.file("out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f :
       {"map.bt", "map.ot", "map.pgm", "map.yaml", "map.png", "static_points.pcd", "map.json"})
    EXPECT_TRUE(std::ifstream(dir.file(std::string("out/") + f)).good()) << f;
  // the PGM/YAML re-read by the project's map_server parser; on the true trajectory, walls land
  // on the true map's walls and the filter leaves (almost) no ghosts
  const OccupancyGrid map = readMapServer(dir.file("out/map.yaml"));
  const MapMetrics m = evaluateMap(map, readMapServer(base + ".map.yaml"), kMapTolerance, false);
  EXPECT_GT(m.precision, 0.99);
  EXPECT_GT(m.recall, 0.8);
  EXPECT_LT(m.ghost_fraction, 0.005);
  // the PNG is a PNG
  std::ifstream png(dir.file("out/map.png"), std::ios::binary);
  char magic[8] = {};
  png.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  // without the filter the people leave ghosts on identical poses
  const auto nf = landscape::test::runCli("map " + base + ".log --trajectory " + base +
                                          ".tum --no-filter --out " + dir.file("nf"));
  ASSERT_EQ(nf.exit_code, 0) << nf.err;
  const MapMetrics m_nf = evaluateMap(readMapServer(dir.file("nf/map.yaml")),
                                      readMapServer(base + ".map.yaml"), kMapTolerance, false);
  EXPECT_GT(m_nf.ghosts, m.ghosts + 10);
}

TEST(MapCli, ATrajectoryOfTheWrongLengthIsRejectedWithNoOutput) {
  landscape::test::TempDir dir;
  const std::string base = landscape::test::sourcePath("data/sample/sample");
  const std::string tum = dir.write("short.tum", "0 0 0 0 0 0 0 1\n0.2 0.1 0 0 0 0 0 1\n");
  const auto r =
      landscape::test::runCli("map " + base + ".log --trajectory " + tum + " --out " + dir.file("out"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("short.tum"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("out")));  // not even the folder the run created
}

TEST(OccupancyMap, DefaultsAreOctoMapsDefaults) {
  const MapParams settings;
  const octomap::OcTree reference(settings.resolution);  // a tree as OctoMap constructs it
  EXPECT_NEAR(settings.prob_hit, reference.getProbHit(), 1e-6);
  EXPECT_NEAR(settings.prob_miss, reference.getProbMiss(), 1e-6);
  EXPECT_NEAR(settings.clamping_min, reference.getClampingThresMin(), 1e-6);
  EXPECT_NEAR(settings.clamping_max, reference.getClampingThresMax(), 1e-6);
  EXPECT_NEAR(settings.occupancy_threshold, reference.getOccupancyThres(), 1e-6);
}

// The flat tables against std::unordered_map on keys that collide in the low bits and grow the
// table many times; clear() keeps them usable.
TEST(FlatKeyMap, AgreesWithUnorderedMapThroughGrowthAndClear) {
  std::mt19937_64 random(3);
  FlatKeyMap<std::uint32_t> map;
  FlatKeySet set;
  std::unordered_map<std::uint64_t, std::uint32_t> reference;
  for (int round = 0; round < 2; ++round) {
    for (std::uint32_t i = 0; i < 50000; ++i) {
      const std::uint64_t key = (random() % 20000) << 20;  // repeats, and equal low bits
      const auto [value, added] = map.tryEmplace(key, i);
      const auto [it, expected_added] = reference.try_emplace(key, i);
      ASSERT_EQ(added, expected_added);
      ASSERT_EQ(*value, it->second);
      ASSERT_EQ(set.insert(key), expected_added);
    }
    EXPECT_EQ(map.size(), reference.size());
    EXPECT_EQ(set.size(), reference.size());
    for (const auto& [key, value] : reference) {
      ASSERT_NE(map.find(key), nullptr);
      EXPECT_EQ(*map.find(key), value);
      EXPECT_TRUE(set.contains(key));
    }
    EXPECT_EQ(map.find(1), nullptr);
    EXPECT_FALSE(set.contains(1));
    map.clear();
    set.clear();
    reference.clear();
    EXPECT_TRUE(map.empty());
    EXPECT_EQ(set.size(), 0u);
  }
}

TEST(VoxelPoints, KeepsTheFirstPointOfEachVoxel) {
  VoxelPoints points(0.1);
  EXPECT_TRUE(points.add({0.01f, 0.01f, 0.0f}));
  EXPECT_FALSE(points.add({0.09f, 0.05f, 0.0f}));  // same voxel
  EXPECT_TRUE(points.add({-0.01f, 0.01f, 0.0f}));  // voxels are aligned at 0: -0.01 is the next one
  EXPECT_TRUE(points.add({0.01f, 0.01f, 0.1f}));
  EXPECT_FALSE(points.add({std::nanf(""), 0.0f, 0.0f}));
  ASSERT_EQ(points.size(), 3u);
  EXPECT_FLOAT_EQ(points.points()[0].x(), 0.01f);
  // the same cloud added ten times is still one point per voxel
  VoxelPoints many(0.05);
  for (int pass = 0; pass < 10; ++pass)
    for (int i = 0; i < 100; ++i) many.add({0.05f * static_cast<float>(i) + 0.01f, 0.0f, 0.0f});
  EXPECT_EQ(many.size(), 100u);
}

// writeMapPoints writes the PCD straight from the points (no copy into a pcl::PointCloud, issue
// #18's memory): the bytes must stay those of PCL's own binary writer.
TEST(VoxelPoints, AreWrittenAsPclWritesABinaryPcd) {
  landscape::test::TempDir dir;
  VoxelPoints points(0.02);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-20.0f, 20.0f);
  for (int i = 0; i < 5000; ++i) points.add({u(rng), u(rng), 0.1f * u(rng)});
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (const auto& p : points.points()) cloud.push_back({p.x(), p.y(), p.z()});
  ASSERT_EQ(pcl::io::savePCDFileBinary(dir.file("pcl.pcd"), cloud), 0);
  writeMapPoints(dir.file("ours.pcd"), "ours.pcd", points);
  const auto bytes = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(bytes(dir.file("ours.pcd")), bytes(dir.file("pcl.pcd")));
  EXPECT_GT(bytes(dir.file("ours.pcd")).size(), 12u * 4000u);
  // an empty set is still a PCD PCL reads
  writeMapPoints(dir.file("empty.pcd"), "empty.pcd", VoxelPoints(0.02));
  pcl::PCLPointCloud2 back;  // (loadPCDFile<PointXYZ> indexes point 0 of an empty cloud: UBSan)
  EXPECT_EQ(pcl::io::loadPCDFile(dir.file("empty.pcd"), back), 0);
  EXPECT_EQ(back.width * back.height, 0u);
  EXPECT_EQ(back.fields.size(), 3u);
  EXPECT_THROW(writeMapPoints(dir.file("missing/x.pcd"), "x.pcd", points), OutputError);
}

namespace {

/// Ray from the origin along `d` (unit) against the axis-aligned box [lo, hi]: the entry
/// distance, or infinity when it misses (slab method).
double rayBox(const Eigen::Vector3d& d, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (0.0 < lo[a] || 0.0 > hi[a]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double near = lo[a] / d[a], far = hi[a] / d[a];
    if (near > far) std::swap(near, far);
    t0 = std::max(t0, near);
    t1 = std::min(t1, far);
  }
  return t0 <= t1 ? t0 : std::numeric_limits<double>::infinity();
}

/// A DynamicMap-layout sequence: a sensor at (0, 0, 1) looking along +x with 40 x 30 beams into
/// a wall at x = 6 (2 m x 3 m box around it) while a 0.5 m box ("a person") crosses at x = 3;
/// writes pcd/NNNNNN.pcd (world frame, the pose in VIEWPOINT, as the benchmark does) and
/// gt_cloud.pcd (world frame, intensity 1 on the person's points).
void writeCrossingSequence(const std::string& folder, int frames) {
  std::filesystem::create_directories(folder + "/pcd");
  Cloud truth;
  for (int f = 0; f < frames; ++f) {
    const double y = -1.5 + 3.0 * f / (frames - 1);  // the person's centre
    const Eigen::Vector3d person_lo(2.75, y - 0.25, -1.0),
        person_hi(3.25, y + 0.25, 0.8);  // sensor frame (z 0 = 1 m)
    Cloud cloud;
    for (int i = 0; i < 40; ++i)
      for (int j = 0; j < 30; ++j) {
        const double yaw = -0.6 + 1.2 * i / 39.0, pitch = -0.35 + 0.6 * j / 29.0;
        const Eigen::Vector3d d(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw),
                                std::sin(pitch));
        const double wall = rayBox(d, {6.0, -10.0, -1.0}, {6.5, 10.0, 5.0});
        const double floor = d.z() < 0 ? -1.0 / d.z() : std::numeric_limits<double>::infinity();
        const double person = rayBox(d, person_lo, person_hi);
        const double r = std::min({wall, floor, person});
        if (!std::isfinite(r) || r > 20.0) continue;
        const Eigen::Vector3d p = r * d;
        BeamPoint b;
        b.x = static_cast<float>(p.x()), b.y = static_cast<float>(p.y()), b.z = static_cast<float>(p.z());
        b.intensity = 0.0f;
        b.beam = static_cast<std::uint32_t>(i * 30 + j);
        b.z += 1.0f;  // the benchmark's frames hold world-frame points
        cloud.push_back(b);
        b.intensity = person == r ? 1.0f : 0.0f;
        truth.push_back(b);
      }
    cloud.sensor_origin_ = Eigen::Vector4f(0.0f, 0.0f, 1.0f, 0.0f);
    cloud.sensor_orientation_ = Eigen::Quaternionf::Identity();
    char name[32];
    std::snprintf(name, sizeof name, "/pcd/%06d.pcd", f);
    savePcdAtomic(folder + name, cloud);
  }
  savePcdAtomic(folder + "/gt_cloud.pcd", truth);
}

}  // namespace

// The DynamicMap benchmark's OctoMap baseline on a sequence with a known answer: the person's
// cells are crossed by later beams to the wall and end free, the wall and floor stay occupied.
TEST(SequenceMap, TheOctoMapBaselineRemovesTheCrossingPersonAndKeepsTheWalls) {
  landscape::test::TempDir dir;
  writeCrossingSequence(dir.file("seq"), 12);
  const auto r = landscape::test::runCli("map " + dir.file("seq") +
                                         " --removal octomap --resolution 0.1 --out " + dir.file("out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"map.bt", "static_points.pcd", "removed_points.pcd", "map.json"})
    EXPECT_TRUE(std::filesystem::exists(dir.file(std::string("out/") + f))) << f;
  const auto eval = landscape::test::runCli("eval dynamic-map " + dir.file("out/static_points.pcd") + " " +
                                            dir.file("seq/gt_cloud.pcd") + " --json -");
  ASSERT_EQ(eval.exit_code, 0) << eval.err;
  const auto j = nlohmann::json::parse(eval.out);
  EXPECT_GT(j["dynamic_points"].get<int>(), 300);
  EXPECT_GT(j["da"].get<double>(), 90.0) << eval.out;
  EXPECT_GT(j["sa"].get<double>(), 90.0) << eval.out;
  // a point sequence carries its poses: a trajectory is a usage error
  const auto bad =
      landscape::test::runCli("map " + dir.file("seq") + " --trajectory x.tum --out " + dir.file("out2"));
  EXPECT_EQ(bad.exit_code, 2);
  // and a laser log carries none: it needs one
  const auto no_poses = landscape::test::runCli(
      "map " + landscape::test::sourcePath("data/sample/sample.log") + " --out " + dir.file("out3"));
  EXPECT_EQ(no_poses.exit_code, 2);
  EXPECT_NE(no_poses.err.find("--trajectory is required"), std::string::npos) << no_poses.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("out3")));
}

// Issue #21, case 4: the map reader allocated what the PGM header said (100000 x 100000: 10 GB)
// and read `image: /dev/zero` forever.
TEST(MapServerProbeFindings, AnImageThatIsNoFileOrSmallerThanItsHeaderIsAnInputError) {
  landscape::test::TempDir dir;
  const std::string yaml =
      "resolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  EXPECT_THROW(readMapServer(dir.write("zero.yaml", "image: /dev/zero\n" + yaml)), InputError);
  dir.write("huge.pgm", "P5\n100000 100000\n255\n" + std::string(64, '\0'));
  try {
    readMapServer(dir.write("huge.yaml", "image: huge.pgm\n" + yaml));
    ADD_FAILURE() << "a 10 GB header accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("needs more pixels than the file holds"), std::string::npos)
        << e.what();
  }
  dir.write("ascii.pgm", "P2\n3000 3000\n255\n0 0 0\n");
  EXPECT_THROW(readMapServer(dir.write("ascii.yaml", "image: ascii.pgm\n" + yaml)), InputError);
  dir.write("ok.pgm", "P5\n2 1\n255\n" + std::string("\xfe\x00", 2));
  EXPECT_EQ(readMapServer(dir.write("ok.yaml", "image: ok.pgm\n" + yaml)).width, 2);
}

// Issue #20 item 4: with no limit, single long returns (robotdata1: up to 80 m among walls within
// 30 m) drew long spikes across map.png; --max-range auto keeps 99.9 % of the returns as surfaces.
TEST(RangeSurvey, TheMaxRangeKeepsAllButTheFarthestTenthOfAPercentWithinTheSensor) {
  landscape::RangeSurvey survey;
  EXPECT_LT(survey.maxRange(), 0.0);  // nothing seen: no limit
  landscape::Scan scan;
  scan.range_max = 80.0f;
  for (int i = 0; i < 1998; ++i) scan.ranges.push_back(static_cast<float>(1 + i % 9));  // walls within 10 m
  scan.ranges.push_back(53.0f);                                                         // two strays
  scan.ranges.push_back(61.0f);
  scan.hit.assign(scan.ranges.size(), 1);
  survey.add(scan);
  EXPECT_DOUBLE_EQ(survey.maxRange(), 9.5);  // 9 m rounded up to the 0.5 m bin
  // never beyond the sensor's no-return reading
  landscape::Scan far;
  far.range_max = 5.0f;
  far.ranges.assign(10, 4.9f);
  far.hit.assign(10, 1);
  landscape::RangeSurvey capped;
  capped.add(far);
  EXPECT_DOUBLE_EQ(capped.maxRange(), 5.0);
  // on a real log, through the CLI
  landscape::test::TempDir dir;
  const auto log = landscape::test::sharedData("cmu16833/robotdata1.log");
  for (const std::string& option : {std::string(), std::string(" --max-range 40")}) {
    const auto r = landscape::test::runCli("slam " + log + " --odometry-only --no-filter --no-png" + option +
                                           " --out " + dir.file("m"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(std::ifstream(dir.file("m/summary.json")));
    EXPECT_DOUBLE_EQ(j["map"]["max_range_m"].get<double>(), option.empty() ? 29.0 : 40.0) << option;
  }
}
