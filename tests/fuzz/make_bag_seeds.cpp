// Writes the bag fuzz target's seeds (scripts/fuzz runs it): small whole bags that rosbag_storage
// writes itself, so the fuzzer starts from indexed bags with compressed chunks, not only from the
// first bytes of a real one. Usage: make_bag_seeds FOLDER
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include <cstring>
#include <string>

namespace {

geometry_msgs::TransformStamped transform(const std::string& parent, const std::string& child, double x,
                                          const ros::Time& stamp) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation.x = x;
  t.transform.rotation.w = 1.0;
  return t;
}

/// Five LaserScans with nav_msgs/Odometry.
void laserBag(const std::string& path, rosbag::CompressionType compression) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  bag.setCompression(compression);
  for (int i = 0; i < 5; ++i) {
    const ros::Time stamp(100.0 + 0.1 * i);
    nav_msgs::Odometry odom;
    odom.header.stamp = stamp;
    odom.child_frame_id = "base_link";
    odom.pose.pose.position.x = 0.1 * i;
    odom.pose.pose.orientation.w = 1.0;
    bag.write("/odom", stamp, odom);
    sensor_msgs::LaserScan scan;
    scan.header.stamp = stamp;
    scan.header.frame_id = "laser";
    scan.angle_min = -1.0f;
    scan.angle_increment = 0.5f;
    scan.range_min = 0.1f;
    scan.range_max = 30.0f;
    scan.ranges = {1.0f, 2.0f, 3.0f, 4.0f, 5.0f};
    bag.write("/scan", stamp, scan);
  }
}

/// Three PointCloud2 of four points with /tf odometry and a /tf_static mount.
void cloudBag(const std::string& path) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  bag.setCompression(rosbag::compression::LZ4);
  tf2_msgs::TFMessage mount;
  mount.transforms.push_back(transform("base_link", "velodyne", 0.3, ros::Time(100.0)));
  bag.write("/tf_static", ros::Time(100.0), mount);
  for (int i = 0; i < 3; ++i) {
    const ros::Time stamp(100.0 + 0.1 * i);
    tf2_msgs::TFMessage odom;
    odom.transforms.push_back(transform("odom", "base_link", 0.5 * i, stamp));
    bag.write("/tf", stamp, odom);
    sensor_msgs::PointCloud2 cloud;
    cloud.header.stamp = stamp;
    cloud.header.frame_id = "velodyne";
    cloud.height = 1;
    cloud.width = 4;
    for (const char* name : {"x", "y", "z"}) {
      sensor_msgs::PointField f;
      f.name = name;
      f.offset = 4 * static_cast<std::uint32_t>(cloud.fields.size());
      f.datatype = sensor_msgs::PointField::FLOAT32;
      f.count = 1;
      cloud.fields.push_back(f);
    }
    cloud.point_step = 12;
    cloud.row_step = 48;
    const float points[12] = {1, 0, 0, 0, 2, 0, 0, 0, 3, 4, 4, 1};
    cloud.data.resize(48);
    std::memcpy(cloud.data.data(), points, 48);
    bag.write("/points", stamp, cloud);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const std::string folder = argv[1];
  laserBag(folder + "/laser-none", rosbag::compression::Uncompressed);
  laserBag(folder + "/laser-bz2", rosbag::compression::BZ2);
  laserBag(folder + "/laser-lz4", rosbag::compression::LZ4);
  cloudBag(folder + "/clouds-lz4");
  return 0;
}
