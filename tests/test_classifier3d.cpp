// The landscape classifier on 3D LiDAR frames: voxel nodes, the ground plane, the range-image
// free-space evidence, and the whole FrameStreamClassifier scored per point on the simulated
// street against the simulator's own labels.
#include <gtest/gtest.h>
#include <pcl/point_types.h>

#include <algorithm>

#include "landscape/classifier/ground.h"
#include "landscape/classifier/sequence_classifier.h"
#include "landscape/core/trajectory.h"
#include "landscape/core/voxel_nodes.h"
#include "landscape/filters/landscape_filter.h"
#include "landscape/sim/simulation3d.h"

using namespace landscape;

TEST(VoxelNodes, OneNodePerVoxelAtTheCentroidOfItsPoints) {
  // two voxels of 1 m (the pose shifts the grid by half a voxel in x)
  const std::vector<Eigen::Vector3f> points = {
      {0.1f, 0.2f, 0.2f}, {0.3f, 0.4f, 0.4f}, {0.7f, 0.2f, 0.2f}, {0.2f, 1.5f, 0.5f}};
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(0.5, 0.0, 0.0);  // x 0.1 -> 0.6, 0.3 -> 0.8, 0.7 -> 1.2
  const VoxelNodes nodes = voxelNodes(points, pose, 1.0);
  ASSERT_EQ(nodes.sensor_points.size(), 3u);
  EXPECT_EQ(nodes.node_of_point, (std::vector<int>{0, 0, 1, 2}));
  EXPECT_TRUE(nodes.sensor_points[0].isApprox(Eigen::Vector3f(0.2f, 0.3f, 0.3f)));  // sensor frame
  EXPECT_TRUE(nodes.sensor_points[1].isApprox(points[2]));
  EXPECT_THROW(voxelNodes(points, pose, 0.0), std::invalid_argument);
}

TEST(Ground, TheLowestPlaneIsGroundNotACarRoofUnderTheSensor) {
  std::vector<Eigen::Vector3f> points;
  for (int x = -20; x <= 20; ++x)
    for (int y = -20; y <= 20; ++y) points.emplace_back(0.5f * x, 0.5f * y, -1.8f);  // the ground, 1.8 m down
  const std::size_t ground_points = points.size();
  for (int x = 0; x < 60; ++x)
    for (int y = 0; y < 60; ++y)
      points.emplace_back(1.0f + 0.05f * x, 0.05f * y, -0.4f);  // a dense roof, 1.4 m up
  points.emplace_back(3.0f, 3.0f, 1.0f);                        // a wall point
  const std::vector<std::uint8_t> ground = groundMask(points);
  std::size_t marked = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(ground[i] != 0, i < ground_points) << "point " << i << " at z " << points[i].z();
    marked += ground[i];
  }
  EXPECT_EQ(marked, ground_points);
  EXPECT_EQ(groundMask({{1.0f, 0.0f, 0.5f}}), std::vector<std::uint8_t>{0}) << "no plane: no ground";
}

namespace {
struct Score {
  std::size_t tp = 0, fp = 0, fn = 0, tn = 0;
  // the movers' points in the ground band: said dynamic as their feet (ground-contact) or left
  // static as ground; and the static points called a mover's foot
  std::size_t contact_dynamic = 0, ground_dynamic = 0, contact_static = 0;
  double precision() const { return static_cast<double>(tp) / static_cast<double>(tp + fp); }
  double recall() const { return static_cast<double>(tp) / static_cast<double>(tp + fn); }
  double staticAccuracy() const { return static_cast<double>(tn) / static_cast<double>(tn + fp); }
};

/// The FrameStreamClassifier on a simulated street of 16 x 512 beams, scored per point.
Score classifyStreet(const SequenceClassifierParams& base, std::size_t* frames_out = nullptr) {
  sim3d::SceneParams settings = sim3d::namedScene("street");
  settings.frames = 24;
  settings.lidar.rings = 16;
  settings.lidar.columns = 512;
  SequenceClassifierParams params = base;
  if (params.rings > 0) {  // the range image of these beams
    params.rings = 16;
    params.columns = 512;
  }
  sim3d::LidarSimulator simulator(settings);
  FrameStreamClassifier classifier(params);
  std::map<std::size_t, std::vector<std::uint8_t>> truth;
  Score score;
  std::size_t frames = 0;
  std::vector<ClassifiedFrame> ready;
  auto tally = [&] {
    for (const auto& c : ready) {
      const auto& dynamic = truth.at(c.frame.index);
      EXPECT_EQ(c.labels.size(), dynamic.size());
      EXPECT_EQ(c.evidence.size(), dynamic.size());
      for (std::size_t i = 0; i < c.labels.size(); ++i) {
        const bool said = c.labels[i] == Label::Dynamic;
        if (said && dynamic[i])
          ++score.tp;
        else if (said)
          ++score.fp;
        else if (dynamic[i])
          ++score.fn;
        else
          ++score.tn;
        EXPECT_NE(c.labels[i], Label::Invalid);
        if (c.evidence[i] == Evidence::GroundContact) {
          EXPECT_EQ(c.labels[i], Label::Dynamic);
          ++(dynamic[i] ? score.contact_dynamic : score.contact_static);
        }
        if (c.evidence[i] == Evidence::Ground && dynamic[i]) ++score.ground_dynamic;
      }
      truth.erase(c.frame.index);
      ++frames;
    }
    ready.clear();
  };
  sim3d::SimFrame f;
  for (std::size_t index = 0; simulator.next(f); ++index) {
    Frame frame;
    frame.index = index;
    frame.cloud = f.cloud;
    truth[index] = f.dynamic;
    classifier.push(std::move(frame), ready);
    tally();
  }
  classifier.finish(ready);
  tally();
  if (frames_out) *frames_out = frames;
  return score;
}
}  // namespace

TEST(FrameStreamClassifier, FindsTheMoversOfASimulatedStreetAndKeepsTheStaticPoints) {
  std::size_t frames = 0;
  const Score s = classifyStreet(SequenceClassifierParams(), &frames);
  EXPECT_EQ(frames, 24u) << "every frame handed back once";
  ASSERT_GT(s.tp + s.fn, 1000u) << "the scene has movers";
  // measured (results_3d --frames 24 --rings 16 --columns 512): precision 0.945, recall 0.542,
  // static accuracy 0.9992; 16 rings see a walker on 4 or 5 of them only
  EXPECT_GT(s.precision(), 0.85);
  EXPECT_GT(s.recall(), 0.45);
  EXPECT_GT(s.staticAccuracy(), 0.995);
}

// The ground band (15 cm) holds the movers' feet and wheels: those standing 5 cm or more above
// the plane under a dynamic node are dynamic, and almost no static ground is taken for a foot.
TEST(FrameStreamClassifier, TheFeetOfMoversInTheGroundBandAreDynamic) {
  const Score s = classifyStreet(SequenceClassifierParams());
  ASSERT_GT(s.contact_dynamic + s.ground_dynamic, 100u) << "the movers reach into the ground band";
  // measured (16 x 512 beams, 24 frames): 54 of the movers' 186 points in the band found (the
  // rest lie within 5 cm of the plane), 4 static points taken for feet
  EXPECT_GT(static_cast<double>(s.contact_dynamic),
            0.2 * static_cast<double>(s.contact_dynamic + s.ground_dynamic));
  EXPECT_LT(5 * s.contact_static, s.contact_dynamic);
}

TEST(FrameStreamClassifier, TheFreeSpaceEvidenceIsWhatFindsMostMovers) {
  SequenceClassifierParams without_image;
  without_image.rings = 0;  // no range image: correspondences and pairs only
  const Score with = classifyStreet(SequenceClassifierParams());
  const Score without = classifyStreet(without_image);
  // measured: recall 0.542 with the range image, 0.048 without
  EXPECT_GT(with.recall(), without.recall() + 0.3);
}

TEST(Ate3d, IsZeroForARigidCopyAndTheRmsOfTheResidualOtherwise) {
  std::vector<Eigen::Vector3d> truth = {{0, 0, 0}, {1, 0, 0}, {2, 1, 0}, {3, 1, 1}, {4, 3, 1}};
  const Eigen::Isometry3d T =
      Eigen::Translation3d(5, -2, 1) * Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 0.3, 1).normalized());
  std::vector<Eigen::Vector3d> moved;
  for (const auto& p : truth) moved.push_back(T * p);
  EXPECT_NEAR(ate3d(moved, truth), 0.0, 1e-9);
  // two points off by +-0.1 m along z, symmetric about the centroid: the alignment cannot absorb it
  std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  std::vector<Eigen::Vector3d> bent = line;
  bent[1].z() = 0.1;
  bent[2].z() = -0.1;
  EXPECT_GT(ate3d(bent, line), 0.03);
  EXPECT_LT(ate3d(bent, line), 0.0708);  // at most the unaligned RMS, sqrt(0.02 / 4)
  EXPECT_THROW(ate3d({}, {}), std::invalid_argument);
  EXPECT_THROW(ate3d(line, truth), std::invalid_argument);
}

// The PCL filter itself on 3D clouds (what a user's pipeline calls): voxel nodes, ground and range
// image set through its setters; indices in cloud order, every point either kept or removed,
// the ground kept.
TEST(LandscapeFilter3D, FiltersAPclPointXyzCloudOfASimulatedStreet) {
  sim3d::SceneParams settings = sim3d::namedScene("street");
  settings.frames = 25;  // the middle one filtered against 24 others, as a sequence's default window
  settings.lidar.rings = 16;
  settings.lidar.columns = 512;
  sim3d::LidarSimulator simulator(settings);
  std::vector<pcl::PointCloud<pcl::PointXYZ>::ConstPtr> clouds;
  std::vector<std::vector<std::uint8_t>> truth;
  sim3d::SimFrame f;
  while (simulator.next(f)) {
    auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    for (const auto& p : f.cloud) cloud->push_back(pcl::PointXYZ(p.x, p.y, p.z));
    cloud->sensor_origin_ = f.cloud.sensor_origin_;
    cloud->sensor_orientation_ = f.cloud.sensor_orientation_;
    clouds.push_back(cloud);
    truth.push_back(f.dynamic);
  }
  LandscapeFilter<pcl::PointXYZ> filter(true);
  filter.setParams(sequenceClassifierDefaults());  // a spinning LiDAR's bounds and object sizes
  filter.setNodeVoxelSize(0.3);
  filter.setGroundThreshold(0.15);
  filter.setRangeImage(16, static_cast<float>(settings.lidar.elevation_min),
                       static_cast<float>(settings.lidar.elevation_max), 512);
  const std::size_t middle = 12;
  filter.setInputCloud(clouds[middle]);
  std::vector<pcl::PointCloud<pcl::PointXYZ>::ConstPtr> window;
  std::vector<int> offsets;
  for (std::size_t a = 0; a < clouds.size(); ++a)
    if (a != middle) {
      window.push_back(clouds[a]);
      offsets.push_back(static_cast<int>(a) - static_cast<int>(middle));
    }
  filter.setWindow(window);
  filter.setWindowOffsets(offsets);
  pcl::Indices kept;
  filter.filter(kept);
  const pcl::IndicesConstPtr removed = filter.getRemovedIndices();
  EXPECT_EQ(kept.size() + removed->size(), clouds[middle]->size());
  EXPECT_TRUE(std::is_sorted(kept.begin(), kept.end()));
  EXPECT_TRUE(std::is_sorted(removed->begin(), removed->end()));
  std::size_t ground = 0, removed_dynamic = 0, dynamic = 0;
  for (std::size_t i = 0; i < clouds[middle]->size(); ++i) {
    ground += filter.getEvidence()[i] == Evidence::Ground;
    dynamic += truth[middle][i];
  }
  for (const int i : *removed) removed_dynamic += truth[middle][static_cast<std::size_t>(i)];
  EXPECT_GT(ground, clouds[middle]->size() / 4) << "a street frame is largely ground";
  for (const int i : *removed) EXPECT_NE(filter.getEvidence()[static_cast<std::size_t>(i)], Evidence::Ground);
  ASSERT_GT(dynamic, 50u);
  EXPECT_GT(removed_dynamic, dynamic / 3)
      << "removed " << removed->size() << " points, " << removed_dynamic << " of " << dynamic << " movers";
  EXPECT_GT(static_cast<double>(removed_dynamic), 0.8 * static_cast<double>(removed->size()))
      << "mostly movers removed";
}
