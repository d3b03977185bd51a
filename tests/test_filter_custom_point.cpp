// LandscapeFilter on a user's own point type, compiled from the template (PCL_NO_PRECOMPILE).
#define PCL_NO_PRECOMPILE
#include <gtest/gtest.h>
#include <pcl/point_types.h>
#include <pcl/register_point_struct.h>

#include "landscape/filters/landscape_filter.h"

struct EIGEN_ALIGN16 RadarPoint {
  PCL_ADD_POINT4D;
  float doppler;
  PCL_MAKE_ALIGNED_OPERATOR_NEW
};
POINT_CLOUD_REGISTER_POINT_STRUCT(RadarPoint,
                                  (float, x, x)(float, y, y)(float, z, z)(float, doppler, doppler))

TEST(CustomPointType, FiltersWithPclNoPrecompile) {
  // A static wall seen twice, and one point that walks away.
  auto make = [](float shift) {
    auto c = std::make_shared<pcl::PointCloud<RadarPoint>>();
    for (int i = 0; i < 60; ++i) {
      RadarPoint p;
      p.x = 3.0f;
      p.y = -1.5f + 0.05f * static_cast<float>(i);
      p.z = 0.0f;
      p.doppler = 0.0f;
      c->push_back(p);
    }
    for (int i = 0; i < 40; ++i) {
      RadarPoint p;
      p.x = -1.0f + 0.05f * static_cast<float>(i);
      p.y = 2.0f;
      p.z = 0.0f;
      p.doppler = 0.0f;
      c->push_back(p);
    }
    RadarPoint mover;
    mover.x = 1.5f;
    mover.y = shift;
    mover.z = 0.0f;
    mover.doppler = 1.0f;
    c->push_back(mover);
    return c;
  };
  auto now = make(0.0f);
  landscape::LandscapeFilter<RadarPoint> filter(true);
  filter.setInputCloud(now);
  // it walked 0.25 m a scan (1.25 m/s at 5 Hz), clearly beyond the ~0.2 m correspondence bound
  filter.setWindow({make(0.25f), make(0.5f), make(0.75f), make(1.0f)});
  filter.setGateRadius(1.0);
  pcl::PointCloud<RadarPoint> kept;
  filter.filter(kept);
  ASSERT_EQ(filter.getRemovedIndices()->size(), 1u);
  EXPECT_EQ(filter.getRemovedIndices()->front(), 100);
  EXPECT_EQ(kept.size(), 100u);
}
