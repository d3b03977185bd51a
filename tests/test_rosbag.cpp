// ROS 1 bags as laser logs: the Freiburg benchmark's bags against their CARMEN logs, and small bags
// written here with rosbag_storage (topic choice, /tf odometry, the laser mount, bad bags).
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "landscape/core/error.h"
#include "landscape/core/trajectory.h"
#include "landscape/io/frame_reader.h"
#include "landscape/io/log_reader.h"
#include "test_support.h"

using namespace landscape;
using landscape::test::sharedData;
using landscape::test::TempDir;

namespace {

std::vector<Scan> readScans(const std::string& path, const BagTopics& topics = {}) {
  auto reader = openLog(path, Format::Auto, topics);
  reader->setWarningHandler([](const std::string&) {});
  std::vector<Scan> scans;
  Scan s;
  while (reader->next(s)) scans.push_back(s);
  return scans;
}

class FreiburgBags : public ::testing::TestWithParam<std::string> {};

TEST_P(FreiburgBags, HoldTheScansOfTheirClf) {
  const std::string name = GetParam();
  const std::vector<Scan> bag = readScans(sharedData("slam-benchmark/bags/" + name + ".bag"));
  const std::vector<Scan> clf = readScans(sharedData("slam-benchmark/" + name + ".clf.gz"));
  ASSERT_EQ(bag.size(), clf.size());
  EXPECT_EQ(openLog(sharedData("slam-benchmark/bags/" + name + ".bag"))->format(), Format::RosBag);
  // the bag is in time order; the clf in its file order (intel steps back 631 times)
  for (std::size_t i = 1; i < bag.size(); ++i) ASSERT_LE(bag[i - 1].timestamp, bag[i].timestamp) << i;
  std::multimap<double, const Scan*> by_time;
  for (const Scan& s : clf) by_time.emplace(s.timestamp, &s);
  std::size_t hits_differ = 0, beams = 0;
  std::vector<double> odometry_gap;
  for (const Scan& b : bag) {
    auto it = by_time.lower_bound(b.timestamp - 1e-6);
    ASSERT_TRUE(it != by_time.end() && std::abs(it->first - b.timestamp) <= 1e-6)
        << std::setprecision(17) << b.timestamp;
    const Scan& c = *it->second;
    by_time.erase(it);
    ASSERT_EQ(b.ranges, c.ranges) << b.index;
    EXPECT_FLOAT_EQ(b.angle_min, c.angle_min);
    for (std::size_t k = 0; k < b.size(); ++k) hits_differ += b.hit[k] != c.hit[k];
    beams += b.size();
    odometry_gap.push_back(std::hypot(b.odometry.x - c.odometry.x, b.odometry.y - c.odometry.y));
  }
  // no returns: the message's range_max against the CARMEN sentinels (aces: 10 beams of 1.3 M)
  EXPECT_LT(static_cast<double>(hits_differ), 1e-4 * static_cast<double>(beams));
  // the clf's odometry is the last ODOM line before each laser line in file order, the bag's the
  // last before the scan's stamp: they agree to centimetres
  std::nth_element(odometry_gap.begin(), odometry_gap.begin() + odometry_gap.size() / 2, odometry_gap.end());
  EXPECT_LT(odometry_gap[odometry_gap.size() / 2], 0.03);
}

INSTANTIATE_TEST_SUITE_P(Benchmark, FreiburgBags, ::testing::Values("intel", "aces", "fr079"));

/// A small bag: `scans` LaserScans on each of `scan_topics` at 10 Hz, the robot driving along x at
/// 1 m/s with odometry on /tf (odom -> base_link) at 5 Hz, the laser 0.2 m ahead (/tf_static).
/// The first beam reads `first_range`, and the chunks are compressed as asked.
void writeBag(const std::string& path, const std::vector<std::string>& scan_topics, int scans,
              bool with_tf = true, float first_range = 1.0f,
              rosbag::CompressionType compression = rosbag::compression::Uncompressed) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  bag.setCompression(compression);
  const ros::Time start(100.0);
  if (with_tf) {
    tf2_msgs::TFMessage mount;
    geometry_msgs::TransformStamped t;
    t.header.stamp = start;
    t.header.frame_id = "base_link";
    t.child_frame_id = "laser";
    t.transform.translation.x = 0.2;
    t.transform.rotation.w = 1.0;
    mount.transforms.push_back(t);
    bag.write("/tf_static", start, mount);
    for (int k = 0; k <= scans / 2 + 1; ++k) {
      tf2_msgs::TFMessage odom;
      geometry_msgs::TransformStamped o;
      o.header.stamp = start + ros::Duration(0.2 * k);
      o.header.frame_id = "odom";
      o.child_frame_id = "base_link";
      o.transform.translation.x = 0.2 * k;
      o.transform.rotation.w = 1.0;
      odom.transforms.push_back(o);
      bag.write("/tf", o.header.stamp, odom);
    }
  }
  for (int i = 0; i < scans; ++i)
    for (const auto& topic : scan_topics) {
      sensor_msgs::LaserScan s;
      s.header.stamp = start + ros::Duration(0.1 * i + 0.05);
      s.header.frame_id = "laser";
      s.angle_min = -1.0f;
      s.angle_increment = 0.5f;
      s.range_min = 0.1f;
      s.range_max = 30.0f;
      s.ranges = {first_range, 0.05f, 30.0f, std::numeric_limits<float>::infinity(), 2.0f};
      bag.write(topic, s.header.stamp, s);
    }
}

TEST(RosBag, TopicsAreTheOnlyOneOfTheirTypeOrTheOneAskedFor) {
  TempDir dir;
  const std::string path = dir.file("two.bag");
  writeBag(path, {"/scan", "/scan_rear"}, 10);
  try {
    readScans(path);
    FAIL() << "two LaserScan topics, none chosen";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "several sensor_msgs/LaserScan topics (/scan, /scan_rear): choose one with --scan-topic"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(readScans(path, {"/scan_rear", ""}).size(), 10u);
  EXPECT_THROW(readScans(path, {"/nope", ""}), InputError);
  EXPECT_THROW(readScans(path, {"/scan", "/odom"}), InputError);  // no such Odometry topic
}

TEST(RosBag, OdometryFromTfIsTheLastPoseBeforeTheScanAndTheLaserMountApplied) {
  TempDir dir;
  const std::string path = dir.file("tf.bag");
  writeBag(path, {"/scan"}, 10);
  const std::vector<Scan> scans = readScans(path);
  ASSERT_EQ(scans.size(), 10u);
  for (const Scan& s : scans) {
    // 1 m/s, /tf at 5 Hz: the pose of the last 0.2 s tick before the scan
    const double tick = std::floor((s.timestamp - 100.0) / 0.2 + 1e-9) * 0.2;
    EXPECT_NEAR(s.odometry.x, tick, 1e-9);
    EXPECT_NEAR(s.sensor.x, tick + 0.2, 1e-9);
    EXPECT_NEAR(s.sensor.y, 0.0, 1e-12);
    EXPECT_FLOAT_EQ(s.angle_min, -1.0f);
    EXPECT_FLOAT_EQ(s.angle_increment, 0.5f);
    // below range_min, at range_max and infinite: no returns
    EXPECT_EQ(s.hit, (std::vector<std::uint8_t>{1, 0, 0, 0, 1}));
  }
  EXPECT_NEAR(scans.front().timestamp, 100.05, 1e-9);
}

TEST(RosBag, BagsReadOneAfterAnotherOrAtOnceEachGiveTheirOwnScans) {
  // the reader reuses closed rosbag::Bag objects: nothing of one file may reach the next, even
  // where the two have the same layout (the same chunk at the same offset)
  TempDir dir;
  for (const auto compression :
       {rosbag::compression::Uncompressed, rosbag::compression::BZ2, rosbag::compression::LZ4}) {
    SCOPED_TRACE(static_cast<int>(compression));
    writeBag(dir.file("a.bag"), {"/scan"}, 6, true, 1.5f, compression);
    writeBag(dir.file("b.bag"), {"/scan"}, 6, true, 2.5f, compression);
    for (int round = 0; round < 3; ++round)
      for (const char* name : {"a.bag", "b.bag"}) {
        const std::vector<Scan> scans = readScans(dir.file(name));
        ASSERT_EQ(scans.size(), 6u);
        for (const Scan& s : scans) EXPECT_FLOAT_EQ(s.ranges[0], name[0] == 'a' ? 1.5f : 2.5f);
      }
    auto a = openLog(dir.file("a.bag"));
    auto b = openLog(dir.file("b.bag"));
    Scan sa, sb;
    for (int i = 0; i < 6; ++i) {
      ASSERT_TRUE(a->next(sa));
      ASSERT_TRUE(b->next(sb));
      EXPECT_FLOAT_EQ(sa.ranges[0], 1.5f);
      EXPECT_FLOAT_EQ(sb.ranges[0], 2.5f);
    }
    EXPECT_FALSE(a->next(sa));
    EXPECT_FALSE(b->next(sb));
  }
  // a bag that fails to open leaves nothing behind for the next one either
  std::ofstream(dir.file("bad.bag")) << "#ROSBAG V2.0\n" << std::string(40, '\x7f');
  EXPECT_THROW(readScans(dir.file("bad.bag")), InputError);
  EXPECT_FLOAT_EQ(readScans(dir.file("b.bag")).at(0).ranges[0], 2.5f);
}

namespace {

geometry_msgs::TransformStamped transformOf(const Eigen::Isometry3d& pose, const std::string& parent,
                                            const std::string& child, const ros::Time& stamp) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation.x = pose.translation().x();
  t.transform.translation.y = pose.translation().y();
  t.transform.translation.z = pose.translation().z();
  const Eigen::Quaterniond q(pose.linear());
  t.transform.rotation.x = q.x(), t.transform.rotation.y = q.y(), t.transform.rotation.z = q.z();
  t.transform.rotation.w = q.w();
  return t;
}

/// A frame's sensor-frame points as a PointCloud2 (x y z intensity FLOAT32, 16 bytes a point).
sensor_msgs::PointCloud2 cloudMessage(const Cloud& cloud, const ros::Time& stamp) {
  sensor_msgs::PointCloud2 m;
  m.header.stamp = stamp;
  m.header.frame_id = "velodyne";
  m.height = 1;
  m.width = static_cast<std::uint32_t>(cloud.size());
  const char* names[] = {"x", "y", "z", "intensity"};
  for (std::uint32_t k = 0; k < 4; ++k) {
    sensor_msgs::PointField f;
    f.name = names[k];
    f.offset = 4 * k;
    f.datatype = sensor_msgs::PointField::FLOAT32;
    f.count = 1;
    m.fields.push_back(f);
  }
  m.point_step = 16;
  m.row_step = 16 * m.width;
  m.is_dense = true;
  m.data.resize(m.row_step);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float v[4] = {cloud[i].x, cloud[i].y, cloud[i].z, cloud[i].intensity};
    std::memcpy(m.data.data() + 16 * i, v, 16);
  }
  return m;
}

/// The LiDAR's mount on the robot: 0.4 m ahead, 1.7 m up, turned 0.2 rad and pitched 0.05 rad.
Eigen::Isometry3d lidarMount() {
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  mount.translate(Eigen::Vector3d(0.4, 0.0, 1.7));
  mount.rotate(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()) *
               Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()));
  return mount;
}

/// A bag of a sequence's frames as a driver and a robot would record them: PointCloud2 in the
/// LiDAR's frame on /points, the robot's odometry on /tf (odom -> base_link, 3D), the mount on
/// /tf_static.
void writeCloudBag(const std::string& sequence, const std::string& bag_path) {
  FrameReader frames(sequence);
  rosbag::Bag bag(bag_path, rosbag::bagmode::Write);
  bag.setCompression(rosbag::compression::LZ4);
  const Eigen::Isometry3d mount = lidarMount();
  tf2_msgs::TFMessage fixed;
  fixed.transforms.push_back(transformOf(mount, "base_link", "velodyne", ros::Time(50.0)));
  bag.write("/tf_static", ros::Time(50.0), fixed);
  Frame frame;
  while (frames.next(frame)) {
    const ros::Time stamp(50.0 + 0.1 * static_cast<double>(frame.index));
    Eigen::Isometry3d sensor = Eigen::Isometry3d::Identity();
    sensor.translation() = frame.cloud.sensor_origin_.head<3>().cast<double>();
    sensor.linear() = frame.cloud.sensor_orientation_.cast<double>().toRotationMatrix();
    tf2_msgs::TFMessage odom;
    odom.transforms.push_back(
        transformOf(sensor * mount.inverse(), "odom", "base_link", stamp - ros::Duration(0.01)));
    bag.write("/tf", stamp - ros::Duration(0.01), odom);
    bag.write("/points", stamp, cloudMessage(frame.cloud, stamp));
  }
}

}  // namespace

TEST(RosBag, APointCloud2BagMadeFromASequenceMapsLikeTheSequence) {
  TempDir dir;
  const std::string sequence = dir.file("street");
  ASSERT_EQ(
      landscape::test::runCli(
          "simulate lidar --scene street --frames 12 --rings 16 --columns 512 --seed 3 --out " + sequence)
          .exit_code,
      0);
  const std::string bag = dir.file("street.bag");
  writeCloudBag(sequence, bag);
  EXPECT_TRUE(isSequenceInput(bag, Format::Auto));
  // frame by frame: the same points in the sensor frame, the same sensor pose
  FrameReader from_sequence(sequence), from_bag(bag);
  EXPECT_EQ(from_bag.format(), Format::RosBag);
  EXPECT_TRUE(from_bag.hasStamps());
  Frame a, b;
  std::size_t frames = 0;
  while (from_sequence.next(a)) {
    ASSERT_TRUE(from_bag.next(b)) << "frame " << frames;
    ASSERT_EQ(a.cloud.size(), b.cloud.size());
    EXPECT_NEAR(b.timestamp, 50.0 + 0.1 * static_cast<double>(frames), 1e-6);
    EXPECT_LT((a.cloud.sensor_origin_ - b.cloud.sensor_origin_).norm(), 1e-4f);
    EXPECT_LT(a.cloud.sensor_orientation_.angularDistance(b.cloud.sensor_orientation_), 1e-5f);
    for (std::size_t i = 0; i < a.cloud.size(); i += 97)
      EXPECT_LT((a.cloud[i].getVector3fMap() - b.cloud[i].getVector3fMap()).norm(), 1e-5f);
    ++frames;
  }
  EXPECT_FALSE(from_bag.next(b));
  EXPECT_EQ(frames, 12u);
  // and `map` with its defaults on either gives the same map
  const auto map_sequence = landscape::test::runCli("map " + sequence + " --no-png --out " + dir.file("m1"));
  ASSERT_EQ(map_sequence.exit_code, 0) << map_sequence.err;
  const auto map_bag = landscape::test::runCli("map " + bag + " --no-png --out " + dir.file("m2"));
  ASSERT_EQ(map_bag.exit_code, 0) << map_bag.err;
  const auto summary = [&](const std::string& folder) {
    std::ifstream in(dir.file(folder + "/map.json"));
    return nlohmann::json::parse(in);
  };
  const auto s1 = summary("m1"), s2 = summary("m2");
  EXPECT_EQ(s1["frames"], s2["frames"]);
  EXPECT_EQ(s1["points"], s2["points"]);
  const double kept1 = s1["kept_points"].get<double>(), kept2 = s2["kept_points"].get<double>();
  EXPECT_NEAR(kept2, kept1, 0.002 * kept1);
  const double leaves1 = s1["leaves"].get<double>(), leaves2 = s2["leaves"].get<double>();
  std::printf("map of the sequence: %.0f points kept, %.0f leaves; of its bag: %.0f, %.0f\n", kept1, leaves1,
              kept2, leaves2);
  EXPECT_NEAR(leaves2, leaves1, 0.002 * leaves1);
  // `slam` too: the bag's trajectory is the sequence's (its stamps are the bag's)
  ASSERT_EQ(landscape::test::runCli("slam " + sequence + " --no-png --out " + dir.file("s1")).exit_code, 0);
  const auto slam_bag = landscape::test::runCli("slam " + bag + " --no-png --out " + dir.file("s2"));
  ASSERT_EQ(slam_bag.exit_code, 0) << slam_bag.err;
  const Trajectory3 t1 = readTum3(dir.file("s1/trajectory.tum")),
                    t2 = readTum3(dir.file("s2/trajectory.tum"));
  ASSERT_EQ(t1.size(), t2.size());
  for (std::size_t i = 0; i < t1.size(); ++i) {
    EXPECT_LT((t1[i].pose.translation() - t2[i].pose.translation()).norm(), 1e-3) << "frame " << i;
    EXPECT_NEAR(t2[i].t, 50.0 + 0.1 * static_cast<double>(i), 1e-6);
  }
  // a LaserScan reader refuses it with a reason
  EXPECT_THROW(openLog(bag), InputError);
}

TEST(RosBag, APointCloud2ThatDoesNotFitItsBytesIsAnInputError) {
  TempDir dir;
  Cloud cloud;
  for (int i = 0; i < 10; ++i) {
    BeamPoint p;
    p.x = 1.0f + static_cast<float>(i), p.y = 2.0f, p.z = 0.5f, p.intensity = 0.0f;
    cloud.push_back(p);
  }
  const auto read = [&](const sensor_msgs::PointCloud2& message) {
    const std::string path = dir.file("bad.bag");
    {
      rosbag::Bag bag(path, rosbag::bagmode::Write);
      nav_msgs::Odometry odom;
      odom.header.stamp = ros::Time(1.0);
      odom.child_frame_id = "velodyne";
      odom.pose.pose.orientation.w = 1.0;
      bag.write("/odom", ros::Time(1.0), odom);
      bag.write("/points", ros::Time(1.5), message);
    }
    FrameReader frames(path);
    Frame frame;
    while (frames.next(frame)) {
    }
    return frame.cloud.size();
  };
  EXPECT_EQ(read(cloudMessage(cloud, ros::Time(1.5))), 10u);
  auto short_data = cloudMessage(cloud, ros::Time(1.5));
  short_data.data.resize(100);
  EXPECT_THROW(read(short_data), InputError);
  auto huge = cloudMessage(cloud, ros::Time(1.5));
  huge.width = 0x7fffffff;
  EXPECT_THROW(read(huge), InputError);
  auto no_z = cloudMessage(cloud, ros::Time(1.5));
  no_z.fields.erase(no_z.fields.begin() + 2);
  EXPECT_THROW(read(no_z), InputError);
  auto outside = cloudMessage(cloud, ros::Time(1.5));
  outside.fields[3].offset = 14;  // intensity would run past its point
  EXPECT_THROW(read(outside), InputError);
  auto nan_points = cloudMessage(cloud, ros::Time(1.5));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan_points.data.data(), &nan, 4);  // a no-return of an organised cloud
  EXPECT_EQ(read(nan_points), 9u);
}

namespace {

struct RecordAt {
  std::size_t header = 0, header_length = 0, data = 0;
};

std::uint32_t u32At(const std::string& bytes, std::size_t at) {
  std::uint32_t v = 0;
  std::memcpy(&v, bytes.data() + at, 4);
  return v;
}

/// Where a bag's top-level records of operation `op` keep their header and data.
std::vector<RecordAt> recordsOf(const std::string& bytes, char op) {
  std::vector<RecordAt> found;
  for (std::size_t at = 13; at + 8 <= bytes.size();) {
    RecordAt r;
    r.header = at + 4;
    r.header_length = u32At(bytes, at);
    r.data = r.header + r.header_length + 4;
    if (bytes.substr(r.header, r.header_length).find(std::string("op=") + op) != std::string::npos)
      found.push_back(r);
    at = r.data + u32At(bytes, r.data - 4);
  }
  return found;
}

/// The bytes of a good 4-scan bag written to `path` with `compression`.
std::string goodBag(const std::string& path, rosbag::CompressionType compression) {
  writeBag(path, {"/scan"}, 4, true, 1.0f, compression);
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

/// `bad` (a bag's bytes) written as bad.bag in `dir` is one InputError naming that file, whose
/// problem contains `problem`.
void expectBagError(TempDir& dir, const std::string& bad, const std::string& problem) {
  const std::string path = dir.write("bad.bag", bad);
  try {
    readScans(path);
    ADD_FAILURE() << "read it; expected " << problem;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(e.problem().find(problem), std::string::npos) << e.what();
  }
}

}  // namespace

// tests/fuzz found both once the bag target started from whole bags (make_bag_seeds): a field of
// a connection's header (an op 0x07 record's data), which rosbag_storage read 15 KB past its
// buffer, and a compressed chunk's size field of 4 GiB, the buffer rosbag_storage allocates.
TEST(RosBag, AConnectionHeaderOrAChunkSizeThatLiesIsAnInputError) {
  TempDir dir;
  const std::string bytes = goodBag(dir.file("ok.bag"), rosbag::compression::LZ4);
  ASSERT_EQ(readScans(dir.file("ok.bag")).size(), 4u);
  const auto expectError = [&](const std::string& bad, const std::string& problem) {
    expectBagError(dir, bad, problem);
  };
  const auto connections = recordsOf(bytes, '\x07');
  ASSERT_FALSE(connections.empty());
  std::string long_field = bytes;
  const std::uint32_t first = u32At(bytes, connections.back().data) + 1000;
  std::memcpy(long_field.data() + connections.back().data, &first, 4);
  expectError(long_field, "runs past its header");
  const auto chunks = recordsOf(bytes, '\x05');
  ASSERT_EQ(chunks.size(), 1u);
  std::string huge_chunk = bytes;
  const std::size_t size_at =
      bytes.find("size=", chunks[0].header) + 5;  // the chunk header's uncompressed size
  ASSERT_LT(size_at, chunks[0].data);
  const std::uint32_t four_gib = 0xffffffffu;
  std::memcpy(huge_chunk.data() + size_at, &four_gib, 4);
  expectError(huge_chunk, "size field");
}

// tests/fuzz found it (fuzz_detect, 2816 runs): a LaserScan whose ranges length field claims
// 1.3e9 floats in a message of 24 more bytes. rosbag's deserializer resizes the vector before it
// checks the bytes (5.2 GB asked of malloc); every message is now walked first.
TEST(RosBag, AMessageArrayLongerThanItsMessageIsAnInputError) {
  TempDir dir;
  const std::string bytes = goodBag(dir.file("ok.bag"), rosbag::compression::Uncompressed);
  ASSERT_EQ(readScans(dir.file("ok.bag")).size(), 4u);
  // the serialized ranges: their count, 5, then 1.0f and 0.05f (writeBag)
  std::string ranges("\x05\x00\x00\x00", 4);
  const float first[2] = {1.0f, 0.05f};
  ranges.append(reinterpret_cast<const char*>(first), sizeof first);
  const std::size_t at = bytes.find(ranges);
  ASSERT_NE(at, std::string::npos);
  std::string bad = bytes;
  const std::uint32_t claimed = 1300000000u;
  std::memcpy(bad.data() + at, &claimed, 4);
  expectBagError(dir, bad, "runs past its");
}

// tests/fuzz found it (fuzz_bag, 210 runs): a bag header whose index_pos names a byte inside a
// record. rosbag_storage seeks there and reads a connection record, taking the bytes it finds for
// a header length (2.3 GB asked of malloc); a chunk info's chunk_pos is read the same way.
TEST(RosBag, AnIndexOrChunkPositionWhereNoRecordStartsIsAnInputError) {
  TempDir dir;
  const std::string bytes = goodBag(dir.file("ok.bag"), rosbag::compression::BZ2);
  ASSERT_EQ(readScans(dir.file("ok.bag")).size(), 4u);
  const auto expectError = [&](const char op, const std::string& name) {
    const auto records = recordsOf(bytes, op);
    ASSERT_FALSE(records.empty());
    const std::size_t field = bytes.find(name + "=", records.front().header) + name.size() + 1;
    ASSERT_LT(field, records.front().data);
    std::string bad = bytes;
    std::uint64_t position = 0;
    std::memcpy(&position, bytes.data() + field, 8);
    position += 2;  // two bytes into the record it named
    std::memcpy(bad.data() + field, &position, 8);
    expectBagError(dir, bad, "points to byte " + std::to_string(position) + ", where no record starts");
  };
  expectError('\x03', "index_pos");
  expectError('\x06', "chunk_pos");
}

// tests/fuzz found it (fuzz_bag, 8373 and 14781 runs): an index record's entry naming a byte
// inside a message record of its lz4 chunk. rosbag_storage reads a header there from the
// decompressed chunk and trusts the length it finds (ASan: SEGV in readHeaderFromBuffer); the
// chunks are now decompressed and walked, and every index entry checked against their records.
TEST(RosBag, AnIndexEntryWhereNoRecordOfItsChunkStartsIsAnInputError) {
  TempDir dir;
  for (const auto compression :
       {rosbag::compression::LZ4, rosbag::compression::BZ2, rosbag::compression::Uncompressed}) {
    const std::string bytes = goodBag(dir.file("ok.bag"), compression);
    ASSERT_EQ(readScans(dir.file("ok.bag")).size(), 4u);
    const auto indexes = recordsOf(bytes, '\x04');
    ASSERT_FALSE(indexes.empty());
    std::string bad = bytes;
    const std::size_t offset_at = indexes.front().data + 8;  // the first entry's offset
    const std::uint32_t moved = u32At(bytes, offset_at) + 2;
    std::memcpy(bad.data() + offset_at, &moved, 4);
    expectBagError(dir, bad, "names byte " + std::to_string(moved) + " of its chunk, where no record starts");
  }
}

TEST(RosBag, BadBagsAreOneInputErrorNamingTheFile) {
  TempDir dir;
  const std::string none = dir.file("none.bag");
  writeBag(none, {"/scan"}, 3, false);  // scans, no odometry at all
  try {
    readScans(none);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), none);
    EXPECT_NE(e.problem().find("no odometry"), std::string::npos) << e.what();
  }
  // a bag cut short
  std::ifstream in(sharedData("slam-benchmark/bags/aces.bag"), std::ios::binary);
  std::string head(4096, '\0');
  in.read(&head[0], static_cast<std::streamsize>(head.size()));
  const std::string cut = dir.write("cut.bag", head);
  EXPECT_THROW(readScans(cut), InputError);
  // simulate noise rewrites text logs: a bag gets a sentence saying so, not "NUL byte in a text line"
  const auto noise = landscape::test::runCli("simulate noise " + sharedData("slam-benchmark/bags/aces.bag") +
                                             " --out " + dir.file("noisy.log"));
  EXPECT_EQ(noise.exit_code, 2);
  EXPECT_NE(noise.err.find("rewrites the poses of text logs only"), std::string::npos) << noise.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("noisy.log")));
  // ROS 2 bags are named as such
  std::filesystem::create_directories(dir.file("ros2"));
  dir.write("ros2/metadata.yaml", "rosbag2_bagfile_information:\n  version: 5\n");
  try {
    readScans(dir.file("ros2"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(e.problem().find("ROS 2 bag"), std::string::npos) << e.what();
  }
}

/// A little-endian uint32, then the field or record bytes of a rosbag 2.0 file.
std::string u32(std::uint32_t v) {
  return std::string{static_cast<char>(v & 0xff), static_cast<char>(v >> 8 & 0xff),
                     static_cast<char>(v >> 16 & 0xff), static_cast<char>(v >> 24 & 0xff)};
}
std::string bagField(const std::string& text, std::uint32_t declared) { return u32(declared) + text; }
std::string bagField(const std::string& text) {
  return bagField(text, static_cast<std::uint32_t>(text.size()));
}
std::string bagRecord(const std::string& header, const std::string& data) {
  return u32(static_cast<std::uint32_t>(header.size())) + header +
         u32(static_cast<std::uint32_t>(data.size())) + data;
}

// tests/fuzz found it (fuzz_bag, 894 runs): a record header whose last field says it is longer than
// what is left of the header. rosbag_storage's ros::Header::parse read past its buffer (ASan:
// heap-buffer-overflow); every record is now checked before rosbag sees the file, the records of
// an uncompressed chunk too.
TEST(RosBag, ARecordHeaderFieldLongerThanItsHeaderIsAnInputError) {
  TempDir dir;
  const std::string magic = "#ROSBAG V2.0\n";
  const std::string op = std::string("op=") + '\x03';
  const std::string index = "index_pos=" + std::string(8, '\0');
  // the fuzzer's input: the last field declares 5 bytes, 4 are left
  const std::string header = bagField(index) + bagField(op, 5);
  const std::string bad = dir.write("field.bag", magic + bagRecord(header, std::string(64, ' ')));
  try {
    readScans(bad);
    ADD_FAILURE() << "read " << bad;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), bad);
    EXPECT_NE(e.problem().find("runs past its header"), std::string::npos) << e.what();
    EXPECT_NE(e.problem().find("byte 13"), std::string::npos) << e.what();
  }
  // the same field inside an uncompressed chunk
  const std::string good_header = bagField(index) + bagField(op);
  const std::string inner = bagRecord(bagField(std::string("op=") + '\x02', 9), "");
  const std::string chunk_header =
      bagField(std::string("op=") + '\x05') + bagField("compression=none") + bagField("size=" + u32(0));
  const std::string first = magic + bagRecord(good_header, std::string(64, ' '));
  const std::string in_chunk = dir.write("chunk.bag", first + bagRecord(chunk_header, inner));
  const std::size_t inner_at = first.size() + 4 + chunk_header.size() + 4;  // the inner record's first byte
  try {
    readScans(in_chunk);
    ADD_FAILURE() << "read " << in_chunk;
  } catch (const InputError& e) {
    EXPECT_NE(e.problem().find("runs past its header"), std::string::npos) << e.what();
    EXPECT_NE(e.problem().find("byte " + std::to_string(inner_at) + ":"), std::string::npos) << e.what();
  }
  // a header length beyond the file
  const std::string huge = dir.write("huge.bag", magic + u32(0x7fffffff) + "x");
  EXPECT_THROW(readScans(huge), InputError);
}

}  // namespace
