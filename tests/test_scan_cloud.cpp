// Scans as PCL clouds: geometry of the beams, beam indices, sensor pose fields.
#include <gtest/gtest.h>
#include <pcl/common/transforms.h>

#include <cmath>

#include "landscape/io/log_reader.h"
#include "landscape/io/scan_cloud.h"
#include "test_support.h"

using namespace landscape;

namespace {
/// A CMU-like scan: 180 beams of 1 degree from -90 degrees.
Scan cmuLikeScan(const Pose2D& sensor) {
  Scan s;
  s.sensor = sensor;
  s.odometry = compose(sensor, {-kCmuLaserOffset, 0.0, 0.0});
  s.angle_min = static_cast<float>(-M_PI / 2);
  s.angle_increment = static_cast<float>(M_PI / 180);
  s.range_max = 81.83f;
  s.ranges.assign(180, 81.83f);
  s.hit.assign(180, 0);
  return s;
}
}  // namespace

TEST(ScanToCloud, AWallAheadLandsWhereItShould) {
  // A wall 3 m ahead of a laser at (2, 1) facing +y (yaw 90 deg): in the odometry frame the
  // wall is the line y = 4. Beams within 60 degrees of straight ahead see it at 3 / cos(a).
  const Pose2D sensor{2.0, 1.0, M_PI / 2};
  Scan scan = cmuLikeScan(sensor);
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const double a = scan.angle(i);
    if (std::abs(a) > M_PI / 3) continue;
    scan.ranges[i] = static_cast<float>(3.0 / std::cos(a));
    scan.hit[i] = 1;
  }
  pcl::PointCloud<BeamPoint> cloud;
  scanToCloud(scan, cloud);
  ASSERT_EQ(cloud.size(), scan.returnCount());
  pcl::PointCloud<BeamPoint> world;
  pcl::transformPointCloud(cloud, world, sensorPose(cloud).cast<float>().matrix());
  for (std::size_t k = 0; k < world.size(); ++k) {
    EXPECT_NEAR(cloud[k].x, 3.0, 1e-5);  // sensor frame: x ahead
    EXPECT_NEAR(world[k].y, 4.0, 1e-5);  // odometry frame: the wall y = 4
    const double a = scan.angle(cloud[k].beam);
    EXPECT_NEAR(world[k].x, 2.0 - 3.0 * std::tan(a), 1e-4);  // counterclockwise beams go to -x
  }
  // Beam 90 of a CMU scan points straight ahead.
  const auto ahead =
      std::find_if(cloud.begin(), cloud.end(), [](const BeamPoint& p) { return p.beam == 90; });
  ASSERT_NE(ahead, cloud.end());
  EXPECT_NEAR(ahead->y, 0.0, 1e-5);
}

TEST(ScanToCloud, NoReturnsAreNotPointsButBeamsAreKept) {
  Scan scan = cmuLikeScan({0, 0, 0});
  for (std::size_t i = 0; i < scan.size(); i += 3) {
    scan.ranges[i] = 1.0f;
    scan.hit[i] = 1;
  }
  pcl::PointCloud<BeamPoint> cloud;
  scanToCloud(scan, cloud);
  ASSERT_EQ(cloud.size(), 60u);
  for (std::size_t k = 0; k < cloud.size(); ++k) EXPECT_EQ(cloud[k].beam, 3 * k);
  // Any PCL point type works; the beam index is only kept where the type has the field.
  pcl::PointCloud<pcl::PointXYZ> plain;
  scanToCloud(scan, plain);
  EXPECT_EQ(plain.size(), 60u);
  EXPECT_FLOAT_EQ(plain[1].x, cloud[1].x);
}

TEST(ScanToCloud, CarriesTheSensorPoseOfARealScan) {
  auto reader = openLog(landscape::test::sharedData("cmu16833/robotdata1.log"));
  Scan scan;
  ASSERT_TRUE(reader->next(scan));
  pcl::PointCloud<BeamPoint> cloud;
  scanToCloud(scan, cloud);
  EXPECT_EQ(cloud.size(), scan.returnCount());
  EXPECT_NEAR(cloud.sensor_origin_.x(), scan.sensor.x, 1e-5);
  EXPECT_NEAR(cloud.sensor_origin_.y(), scan.sensor.y, 1e-5);
  EXPECT_NEAR(yawOf(cloud.sensor_orientation_), scan.sensor.theta, 1e-6);
  EXPECT_EQ(cloud.header.seq, 0u);
  // Every point lies at its beam's range.
  for (const auto& p : cloud) EXPECT_NEAR(std::hypot(p.x, p.y), scan.ranges[p.beam], 1e-4);
}
