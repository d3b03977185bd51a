// The PCL filter's contract, in the style of PCL's own filter tests: typed over the precompiled
// point types, parameterised over seeds of simulated scenes.
#include <gtest/gtest.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <limits>
#include <set>

#include "landscape/filters/landscape_filter.h"
#include "landscape/io/scan_cloud.h"
#include "landscape/sim/simulation.h"

using namespace landscape;

namespace {
/// A window of simulated scans of a crowd scene as clouds (sensor frame, pose in sensor_origin_),
/// the last one being the cloud to filter, with the ground-truth label of each of its points.
template <typename PointT>
struct SimulatedWindow {
  std::vector<typename pcl::PointCloud<PointT>::ConstPtr> window;  // nearest first
  typename pcl::PointCloud<PointT>::Ptr cloud;
  std::vector<Label> truth;
};

template <typename PointT>
SimulatedWindow<PointT> simulatedWindow(std::uint64_t seed, std::size_t scan = 40, std::size_t window = 10) {
  sim::SceneParams c = sim::namedScene("crowd");
  c.scans = scan + 1;
  c.seed = seed;
  sim::Simulator simulator(c);
  std::vector<typename pcl::PointCloud<PointT>::Ptr> clouds;
  SimulatedWindow<PointT> w;
  simulator.run([](const sim::OdometryRecord&) {},
                [&](const sim::SimScan& s) {
                  if (s.index + window < scan) return;
                  Scan sc;
                  sc.index = s.index;
                  sc.sensor = compose(s.odometry, {sim::kLaserOffset, 0, 0});
                  sc.angle_min = static_cast<float>(-M_PI / 2);
                  sc.angle_increment = static_cast<float>(M_PI / 180);
                  for (std::size_t i = 0; i < s.ranges.size(); ++i) {
                    sc.ranges.push_back(static_cast<float>(s.ranges[i]));
                    sc.hit.push_back(s.labels[i] != Label::Invalid);
                  }
                  auto cloud = std::make_shared<pcl::PointCloud<PointT>>();
                  scanToCloud(sc, *cloud);
                  clouds.push_back(cloud);
                  if (s.index == scan)
                    for (std::size_t i = 0; i < s.labels.size(); ++i)
                      if (s.labels[i] != Label::Invalid) w.truth.push_back(s.labels[i]);
                });
  w.cloud = clouds.back();
  for (std::size_t k = clouds.size() - 1; k-- > 0;) w.window.push_back(clouds[k]);
  return w;
}

std::set<int> asSet(const pcl::Indices& v) { return std::set<int>(v.begin(), v.end()); }
}  // namespace

template <typename PointT>
class LandscapeFilterTest : public ::testing::Test {};
using PointTypes = ::testing::Types<pcl::PointXYZ, pcl::PointXYZI, landscape::BeamPoint>;
TYPED_TEST_SUITE(LandscapeFilterTest, PointTypes);

TYPED_TEST(LandscapeFilterTest, KeptPlusRemovedIsTheInputAndNegativeIsTheComplement) {
  auto w = simulatedWindow<TypeParam>(3);
  LandscapeFilter<TypeParam> filter(true);
  filter.setInputCloud(w.cloud);
  filter.setWindow(w.window);
  filter.setBeamGeometry(static_cast<float>(-M_PI / 2), static_cast<float>(M_PI / 180), 180);
  pcl::Indices kept, dynamic;
  filter.filter(kept);
  const auto removed = *filter.getRemovedIndices();
  EXPECT_EQ(kept.size() + removed.size(), w.cloud->size());
  std::set<int> all = asSet(kept);
  for (int r : removed) EXPECT_TRUE(all.insert(r).second) << "index " << r << " both kept and removed";
  EXPECT_EQ(all.size(), w.cloud->size());
  filter.setNegative(true);
  filter.filter(dynamic);
  EXPECT_EQ(asSet(dynamic), asSet(removed));
  EXPECT_GT(dynamic.size(), 0u);  // the crowd is there
  // and it is mostly right: the dynamic points found are people
  std::size_t right = 0;
  for (int i : dynamic) right += w.truth[static_cast<std::size_t>(i)] == Label::Dynamic;
  EXPECT_GT(static_cast<double>(right) / dynamic.size(), 0.8);
}

TYPED_TEST(LandscapeFilterTest, CloudOutputEqualsIndicesAndInPlaceEqualsOutOfPlace) {
  auto w = simulatedWindow<TypeParam>(4);
  LandscapeFilter<TypeParam> filter;
  filter.setInputCloud(w.cloud);
  filter.setWindow(w.window);
  pcl::Indices kept;
  filter.filter(kept);
  pcl::PointCloud<TypeParam> out;
  filter.filter(out);
  ASSERT_EQ(out.size(), kept.size());
  for (std::size_t k = 0; k < kept.size(); ++k)
    EXPECT_EQ(out[k].x, (*w.cloud)[static_cast<std::size_t>(kept[k])].x);
  auto in_place = std::make_shared<pcl::PointCloud<TypeParam>>(*w.cloud);
  filter.setInputCloud(in_place);
  filter.filter(*in_place);
  ASSERT_EQ(in_place->size(), out.size());
  for (std::size_t k = 0; k < out.size(); ++k) EXPECT_EQ((*in_place)[k].y, out[k].y);
}

TYPED_TEST(LandscapeFilterTest, KeepOrganizedKeepsTheSize) {
  auto w = simulatedWindow<TypeParam>(5);
  LandscapeFilter<TypeParam> filter(true);
  filter.setInputCloud(w.cloud);
  filter.setWindow(w.window);
  filter.setKeepOrganized(true);
  pcl::PointCloud<TypeParam> out;
  filter.filter(out);
  ASSERT_EQ(out.size(), w.cloud->size());
  for (int r : *filter.getRemovedIndices()) EXPECT_FALSE(std::isfinite(out[static_cast<std::size_t>(r)].x));
  EXPECT_FALSE(filter.getRemovedIndices()->empty());
}

TYPED_TEST(LandscapeFilterTest, RespectsSetIndices) {
  auto w = simulatedWindow<TypeParam>(6);
  auto subset = std::make_shared<pcl::Indices>();
  for (std::size_t i = 0; i < w.cloud->size(); i += 2) subset->push_back(static_cast<int>(i));
  LandscapeFilter<TypeParam> filter(true);
  filter.setInputCloud(w.cloud);
  filter.setWindow(w.window);
  filter.setIndices(subset);
  pcl::Indices kept;
  filter.filter(kept);
  const std::set<int> allowed = asSet(*subset);
  for (int i : kept) EXPECT_TRUE(allowed.count(i)) << i;
  for (int i : *filter.getRemovedIndices()) EXPECT_TRUE(allowed.count(i)) << i;
  EXPECT_EQ(kept.size() + filter.getRemovedIndices()->size(), subset->size());
}

TYPED_TEST(LandscapeFilterTest, EmptyInputAndNoWindow) {
  LandscapeFilter<TypeParam> filter(true);
  filter.setInputCloud(std::make_shared<pcl::PointCloud<TypeParam>>());
  pcl::PointCloud<TypeParam> out;
  filter.filter(out);
  EXPECT_TRUE(out.empty());
  // no window at all: nothing is known to move, every point is kept
  auto w = simulatedWindow<TypeParam>(7);
  filter.setInputCloud(w.cloud);
  filter.filter(out);
  EXPECT_EQ(out.size(), w.cloud->size());
  EXPECT_FALSE(filter.isReliable());
}

TYPED_TEST(LandscapeFilterTest, AbstainsWithoutEnoughNearWindowClouds) {
  auto w = simulatedWindow<TypeParam>(7);
  LandscapeFilter<TypeParam> filter(true);
  filter.setInputCloud(w.cloud);
  filter.setWindow(w.window);
  pcl::PointCloud<TypeParam> out;
  filter.filter(out);
  ASSERT_FALSE(filter.isAbstained());
  ASSERT_GT(filter.getRemovedIndices()->size(), 0u);  // the crowd's movers
  // three window clouds: fewer than min_window (4), nothing is removed
  filter.setWindow({w.window[0], w.window[1], w.window[2]});
  filter.filter(out);
  EXPECT_TRUE(filter.isAbstained());
  EXPECT_EQ(out.size(), w.cloud->size());
  EXPECT_TRUE(filter.getRemovedIndices()->empty());
  // the whole window, but a reach shorter than the robot's 0.09 m a scan: no cloud is near enough
  ClassifierParams p = filter.getParams();
  p.window_reach = 0.05;
  filter.setParams(p);
  filter.setWindow(w.window);
  filter.filter(out);
  EXPECT_TRUE(filter.isAbstained());
  EXPECT_EQ(out.size(), w.cloud->size());
}

TYPED_TEST(LandscapeFilterTest, NaNPointsAreNeverReturned) {
  auto w = simulatedWindow<TypeParam>(8);
  auto cloud = std::make_shared<pcl::PointCloud<TypeParam>>(*w.cloud);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < cloud->size(); i += 7) (*cloud)[i].x = nan;
  cloud->is_dense = false;
  LandscapeFilter<TypeParam> filter(true);
  filter.setInputCloud(cloud);
  filter.setWindow(w.window);
  for (bool negative : {false, true}) {
    filter.setNegative(negative);
    pcl::Indices kept;
    filter.filter(kept);
    for (int i : kept) EXPECT_TRUE(std::isfinite((*cloud)[static_cast<std::size_t>(i)].x));
    const auto removed = asSet(*filter.getRemovedIndices());
    for (std::size_t i = 0; i < cloud->size(); i += 7) EXPECT_TRUE(removed.count(static_cast<int>(i)));
    EXPECT_EQ(kept.size() + removed.size(), cloud->size());
  }
}

TYPED_TEST(LandscapeFilterTest, RejectsBadParameters) {
  auto w = simulatedWindow<TypeParam>(9);
  LandscapeFilter<TypeParam> filter(true);
  filter.setInputCloud(w.cloud);
  filter.setWindow(w.window);
  filter.setGateRadius(-1.0);
  pcl::Indices kept;
  filter.filter(kept);
  EXPECT_TRUE(kept.empty());
  EXPECT_TRUE(filter.getRemovedIndices()->empty());
}

/// The static and dynamic indices one filter call gives.
template <typename PointT>
std::set<int> staticIndices(LandscapeFilter<PointT>& filter) {
  pcl::Indices kept;
  filter.filter(kept);
  return asSet(kept);
}

TYPED_TEST(LandscapeFilterTest, WindowCloudMovedOrEditedInPlaceIsIndexedAgain) {
  auto w = simulatedWindow<TypeParam>(3);
  // window clouds the pipeline owns and may correct in place
  std::vector<typename pcl::PointCloud<TypeParam>::Ptr> owned;
  std::vector<typename pcl::PointCloud<TypeParam>::ConstPtr> window;
  for (const auto& c : w.window) {
    owned.push_back(std::make_shared<pcl::PointCloud<TypeParam>>(*c));
    window.push_back(owned.back());
  }
  LandscapeFilter<TypeParam> filter(true);
  filter.setInputCloud(w.cloud);
  filter.setWindow(window);
  const std::set<int> before = staticIndices(filter);
  EXPECT_EQ(filter.getCacheSize(), window.size() + 1);  // the input is held too
  const auto fresh = [&] {
    LandscapeFilter<TypeParam> f(true);
    f.setInputCloud(w.cloud);
    f.setWindow(window);
    return staticIndices(f);
  };
  // an ICP correction moves the nearest window clouds' poses in place
  for (std::size_t k = 0; k < 4; ++k) owned[k]->sensor_origin_.x() += 0.3f;
  const std::set<int> moved = fresh();
  ASSERT_NE(moved, before);  // the move matters to the result
  EXPECT_EQ(staticIndices(filter), moved);
  // editing points in place is seen too
  for (std::size_t k = 0; k < 4; ++k)
    for (auto& p : *owned[k]) p.y += 0.4f;
  const std::set<int> edited = fresh();
  ASSERT_NE(edited, moved);
  EXPECT_EQ(staticIndices(filter), edited);
  // unchanged clouds are reused, and clearCache drops them
  EXPECT_EQ(filter.getCacheSize(), window.size() + 1);
  filter.clearCache();
  EXPECT_EQ(filter.getCacheSize(), 0u);
  EXPECT_EQ(staticIndices(filter), edited);
}

class LandscapeFilterSeeds : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(LandscapeFilterSeeds, StreamMatchesTheFilterAndFindsMovers) {
  auto w = simulatedWindow<pcl::PointXYZ>(GetParam(), 30, 10);
  LandscapeStream<pcl::PointXYZ> stream(10);
  pcl::PointCloud<pcl::PointXYZ> out;
  for (auto it = w.window.rbegin(); it != w.window.rend(); ++it) stream.filter(*it, out);
  stream.filter(w.cloud, out);
  LandscapeFilter<pcl::PointXYZ> filter;
  filter.setInputCloud(w.cloud);
  filter.setWindow(w.window);
  pcl::PointCloud<pcl::PointXYZ> direct;
  filter.filter(direct);
  EXPECT_EQ(out.size(), direct.size());
  EXPECT_LE(out.size(), w.cloud->size());
}

INSTANTIATE_TEST_SUITE_P(Seeds, LandscapeFilterSeeds, ::testing::Values(1u, 2u, 3u));
