// Single-cloud readers (PCD, PLY, CSV, KITTI), format detection, DynamicMap folders.
#include <gtest/gtest.h>
#include <pcl/common/point_tests.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "landscape/core/error.h"
#include "landscape/io/cloud_io.h"
#include "landscape/io/frame_reader.h"
#include "landscape/io/scan_cloud.h"
#include "test_support.h"

using namespace landscape;
using landscape::test::sharedData;
using landscape::test::TempDir;

TEST(CloudIo, ReadsTheKoidePcdPair) {
  const auto target = sharedData("registration-pairs/koide/251370668.pcd");
  EXPECT_EQ(detectFormat(target), Format::Pcd);
  const Cloud cloud = loadCloud(target);
  EXPECT_EQ(cloud.size(), 69088u);
  EXPECT_EQ(cloud.back().beam, 69087u);
  EXPECT_EQ(loadCloud(sharedData("registration-pairs/koide/251371071.pcd")).size(), 69792u);
}

TEST(CloudIo, ReadsEveryPclTestCloud) {
  for (const char* name :
       {"bun0.pcd", "bun4.pcd", "bunny.pcd", "car6.pcd", "lamppost.pcd", "milk.pcd", "five_people.pcd"}) {
    const auto path = sharedData(std::string("pcl-test/") + name);
    pcl::PointCloud<pcl::PointXYZ> reference;
    ASSERT_EQ(pcl::io::loadPCDFile(path, reference), 0) << name;
    std::size_t finite = 0;
    for (const auto& p : reference) finite += pcl::isFinite(p) ? 1 : 0;
    // NaN points of organised clouds (five_people) are not points; the rest keep their index.
    const Cloud cloud = loadCloud(path);
    EXPECT_EQ(cloud.size(), finite) << name;
    for (const auto& p : cloud) EXPECT_FLOAT_EQ(p.x, reference[p.beam].x);
  }
}

TEST(CloudIo, ReadsTheCarCsvWithAndWithoutHeader) {
  const auto with_header = sharedData("registration-pairs/libpointmatcher-car/car_cloud400.csv");
  const auto without = sharedData("registration-pairs/libpointmatcher-car/car_cloud401.csv");
  EXPECT_EQ(detectFormat(with_header), Format::Csv);
  EXPECT_EQ(detectFormat(without), Format::Csv);
  const Cloud a = loadCloud(with_header), b = loadCloud(without);
  EXPECT_GT(a.size(), 10000u);
  EXPECT_GT(b.size(), 10000u);
  TempDir dir;
  const Cloud c = loadCloud(dir.write("c.csv", "a,z,y,x\n0,3,2,1\n0, 6 ,5,4\n"));
  ASSERT_EQ(c.size(), 2u);
  EXPECT_FLOAT_EQ(c[1].x, 4.0f);
  EXPECT_FLOAT_EQ(c[1].z, 6.0f);
  EXPECT_THROW(loadCloud(dir.write("d.csv", "1,2,3\n4,5\n")), InputError);
  EXPECT_THROW(loadCloud(dir.write("e.csv", "1 2 3\n4 5 nan\n")), InputError);
}

TEST(CloudIo, ReadsKittiBinAndLabels) {
  const auto bin = sharedData("kitti-format/semantickitti_seq00_000000.bin");
  const Cloud cloud = loadCloud(bin);
  EXPECT_EQ(detectFormat(bin), Format::Kitti);
  EXPECT_EQ(cloud.size(), 50u);
  const auto labels =
      loadKittiLabels(sharedData("kitti-format/semantickitti_seq00_000000.label"), cloud.size());
  EXPECT_EQ(labels.size(), 50u);
  EXPECT_EQ(loadCloud(sharedData("kitti-format/kitti_training_velodyne_000000.bin")).size(), 800u);
  EXPECT_THROW(loadKittiLabels(sharedData("kitti-format/semantickitti_seq00_000000.label"), 51), InputError);
  EXPECT_TRUE(isMovingKittiClass(252u | (7u << 16)));
  EXPECT_FALSE(isMovingKittiClass(40u));
}

TEST(CloudIo, ReadsPlyWrittenByPcl) {
  TempDir dir;
  pcl::PointCloud<pcl::PointXYZ> bunny;
  ASSERT_EQ(pcl::io::loadPCDFile(sharedData("pcl-test/bunny.pcd"), bunny), 0);
  const std::string ply = dir.file("bunny.ply");
  ASSERT_EQ(pcl::io::savePLYFileBinary(ply, bunny), 0);
  EXPECT_EQ(detectFormat(ply), Format::Ply);
  const Cloud cloud = loadCloud(ply);
  ASSERT_EQ(cloud.size(), bunny.size());
  EXPECT_FLOAT_EQ(cloud[10].y, bunny[10].y);
}

// The KTH DynamicMap benchmark's frames hold world-frame points, VIEWPOINT the LiDAR pose (the
// rays' origin): the reader gives them in the sensor frame, so that the pose moves them back onto
// the file's points. `--points-frame sensor` reads PCL's convention (the points as written).
TEST(CloudIo, ReadsADynamicMapFolderWithWorldPointsAndPosesFromViewpoint) {
  TempDir dir;
  std::filesystem::create_directory(dir.file("pcd"));
  for (int i = 0; i < 3; ++i) {
    Cloud c;
    c.push_back(BeamPoint{});
    c.back().x = static_cast<float>(i);
    c.back().y = 4.0f;
    c.sensor_origin_ = Eigen::Vector4f(1.0f + i, 2.0f, 0.5f, 0.0f);
    c.sensor_orientation_ = sensorOrientation({0, 0, 0.1 * i});
    char name[32];
    std::snprintf(name, sizeof name, "pcd/%06d.pcd", i);
    savePcdAtomic(dir.file(name), c);
  }
  EXPECT_EQ(detectFormat(dir.path()), Format::DynamicMap);
  for (const PointsFrame asked : {PointsFrame::Auto, PointsFrame::Sensor}) {
    FrameReader reader(dir.path(), Format::Auto, {}, asked);
    EXPECT_EQ(reader.pointsFrame(), asked == PointsFrame::Auto ? PointsFrame::World : PointsFrame::Sensor);
    EXPECT_EQ(reader.knownFrameCount(), 3u);
    Frame frame;
    int n = 0;
    while (reader.next(frame)) {
      EXPECT_FLOAT_EQ(frame.cloud.sensor_origin_.x(), 1.0f + n);
      EXPECT_NEAR(yawOf(frame.cloud.sensor_orientation_), 0.1 * n, 1e-6);
      const Eigen::Vector3f read = frame.cloud[0].getVector3fMap();
      const Eigen::Vector3f world =
          Eigen::Translation3f(frame.cloud.sensor_origin_.head<3>()) * frame.cloud.sensor_orientation_ * read;
      const Eigen::Vector3f written(static_cast<float>(n), 4.0f, 0.0f);
      if (asked == PointsFrame::Auto) {
        EXPECT_LT((world - written).norm(), 1e-5f) << "frame " << n << ": " << world.transpose();
      } else {
        EXPECT_LT((read - written).norm(), 1e-6f) << "frame " << n << ": " << read.transpose();
      }
      ++n;
    }
    EXPECT_EQ(n, 3);
  }
  // KITTI velodyne clouds are LiDAR-frame by definition: "world" is refused with a reason
  std::filesystem::create_directory(dir.file("kitti"));
  std::filesystem::create_directory(dir.file("kitti/velodyne"));
  dir.write("kitti/velodyne/000000.bin", std::string(16, '\0'));
  dir.write("kitti/poses.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n");
  try {
    FrameReader kitti(dir.file("kitti"), Format::Auto, {}, PointsFrame::World);
    ADD_FAILURE() << "read KITTI points as world-frame";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sensor frame"), std::string::npos) << e.what();
  }
}

TEST(CloudIo, DetectsFormatFromContentNotExtension) {
  TempDir dir;
  EXPECT_EQ(detectFormat(dir.write("x.txt", "O 1 2 3 4\n")), Format::Cmu);
  EXPECT_EQ(detectFormat(dir.write("y.dat", "# comment\nFLASER 1 1 0 0 0 0 0 0 0 h 0\n")), Format::Carmen);
  EXPECT_EQ(detectFormat(dir.write("z.log", "Odometry 1 2 3\n")), Format::Dpslam);
  EXPECT_EQ(detectFormat(dir.write("w.log", "1 2 3\n")), Format::Csv);
  EXPECT_THROW(detectFormat(dir.write("v.log", "hello world\n")), InputError);
  EXPECT_THROW(detectFormat(dir.write("u.log", "")), InputError);
  EXPECT_THROW(detectFormat(dir.file("missing.log")), InputError);
}

// Regression tests for the fuzzers' findings (tests/fuzz, `make fuzz`).
namespace {
/// What loadCloud said of a PCD: the line and message of its InputError, if it threw one.
struct PcdError {
  bool thrown = false;
  std::size_t line = 0;
  std::string message;
};
PcdError pcdError(const std::string& path) {
  try {
    loadCloud(path, Format::Pcd);
  } catch (const InputError& e) {
    return {true, e.line(), e.what()};
  }
  return {};
}
}  // namespace

TEST(CloudIoFuzzFindings, AnEmptyPcdIsAnInputErrorNotACrashInPcl) {
  landscape::test::TempDir dir;
  const std::string path = dir.write("empty.pcd", "");
  EXPECT_THROW(loadCloud(path, Format::Pcd), InputError);
}

TEST(CloudIoFuzzFindings, APlyWithZeroVerticesIsAnEmptyCloud) {
  landscape::test::TempDir dir;
  const std::string path =
      dir.write("zero.ply",
                "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                "property float z\nend_header\n0 0 0\n1 0 0\n0 0 0\n");
  EXPECT_TRUE(loadCloud(path, Format::Ply).empty());
}

TEST(CloudIoFuzzFindings, APcdHeaderWithoutFieldsOrDataIsAnInputErrorNamingTheLine) {
  landscape::test::TempDir dir;
  const std::string no_data =
      dir.write("nodata.pcd", "# .PCD v.5\nVERSION .cii\n0.05 0.11 0.07\n0.05 0.12 0.06\n");
  const PcdError no_data_error = pcdError(no_data);
  ASSERT_TRUE(no_data_error.thrown) << "accepted a PCD without a header";
  EXPECT_EQ(no_data_error.line, 3u) << no_data_error.message;
  const std::string truncated = dir.write(
      "short.pcd",
      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 10\nHEIGHT 1\nPOINTS 10\nDATA binary\n123");
  EXPECT_THROW(loadCloud(truncated, Format::Pcd), InputError);
  const std::string mismatch = dir.write(
      "mismatch.pcd", "FIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n");
  EXPECT_THROW(loadCloud(mismatch, Format::Pcd), InputError);
}

// CI's fuzz_pcd run (stop 10): a header with COUNT 0 and repeated HEIGHT/POINTS entries made
// pcl::PCDReader::readHeader throw std::out_of_range, which escaped as a crash.
TEST(CloudIoFuzzFindings, AZeroCountOrARepeatedPcdEntryIsAnInputErrorNotAnEscapedException) {
  landscape::test::TempDir dir;
  const std::string zero_count =
      dir.write("zero_count.pcd",
                "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 0 1 1\nWIDTH 1\nHEIGHT 1\n"
                "POINTS 1\nDATA ascii\n1 2\n");
  const PcdError zero_count_error = pcdError(zero_count);
  ASSERT_TRUE(zero_count_error.thrown) << "accepted COUNT 0";
  EXPECT_EQ(zero_count_error.line, 8u) << zero_count_error.message;
  EXPECT_NE(zero_count_error.message.find("COUNT"), std::string::npos) << zero_count_error.message;
  const std::string repeated =
      dir.write("repeated.pcd",
                "FIELDS x y z\nHEIGHT 1\nPOINTS 3\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\n"
                "HEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n");
  const PcdError repeated_error = pcdError(repeated);
  ASSERT_TRUE(repeated_error.thrown) << "accepted SIZE after POINTS";
  EXPECT_EQ(repeated_error.line, 4u) << repeated_error.message;  // out of the specification's order
  const std::string twice = dir.write(
      "twice.pcd",
      "FIELDS x y z\nSIZE 4 4 4\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n");
  const PcdError twice_error = pcdError(twice);
  ASSERT_TRUE(twice_error.thrown) << "accepted a repeated SIZE";
  EXPECT_EQ(twice_error.line, 3u) << twice_error.message;
  // the fuzzer's own input, byte for byte
  const unsigned char found[] = {0x23, 0x20, 0x2e, 0x50, 0x43, 0x44, 0x20, 0x76, 0x2e, 0x35, 0x20, 0x08,
                                 0x20, 0xae, 0x00, 0x2e, 0x35, 0x0a, 0x46, 0x49, 0x45, 0x4c, 0x44, 0x53,
                                 0x20, 0x78, 0x20, 0x24, 0x24, 0x24, 0x24, 0x24, 0x24, 0x24, 0x24, 0x24,
                                 0x24, 0x24, 0x24, 0x24, 0x24, 0x24, 0x24, 0x24, 0x24, 0x24, 0x24, 0x24,
                                 0x24, 0x24, 0x20, 0x2f, 0x2f, 0x2f, 0x2f, 0x2f, 0x2f, 0x2f, 0x2f, 0x2f,
                                 0x2f, 0x44, 0x41, 0x54, 0x41, 0x2f, 0xff, 0xff, 0xdf, 0xff, 0x37, 0x0a};
  std::string text(reinterpret_cast<const char*>(found), sizeof(found));
  text +=
      "HEIGHT 1\nPOINTS  f$$$$y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 0 1 1\nWIDTH 361\nHEIGHT 1\nPOINTS "
      "361\nDATA\x0b"
      "ascii\n0530.025 0.11SIZE]349 0.0\xff\xff\xff\xff.0\xff\xff\n";
  EXPECT_THROW(loadCloud(dir.write("found.pcd", text), Format::Pcd), InputError);
}

// fuzz_pcd: a body line of an ASCII PCD starting with a header word (COLUMNS) made PCL's reader
// drop its field list and read out of bounds (segfault).
TEST(CloudIoFuzzFindings, AHeaderWordInAnAsciiBodyIsAnInputErrorNamingTheLine) {
  landscape::test::TempDir dir;
  const std::string path =
      dir.write("columns.pcd",
                "VERSION .5\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
                "POINTS 3\nDATA ascii\n1 2 3\nCOLUMNS0.005#/\n\n4 5 6\n");
  const PcdError path_error = pcdError(path);
  ASSERT_TRUE(path_error.thrown) << "accepted a header word in the data";
  EXPECT_EQ(path_error.line, 11u) << path_error.message;
  // nan and inf are numbers here, as PCL writes them
  const std::string nan =
      dir.write("nan.pcd",
                "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
                "POINTS 2\nDATA ascii\nnan nan nan\n1 2 3\n");
  EXPECT_EQ(loadCloud(nan, Format::Pcd).size(), 1u);
}

// fuzz_pcd: a header line of only "\r" ends PCL's header parsing early; it then dereferenced a
// null field list (segfault).
TEST(CloudIoFuzzFindings, ABlankNonEmptyHeaderLineIsAnInputErrorNamingTheLine) {
  landscape::test::TempDir dir;
  const std::string path =
      dir.write("cr.pcd",
                "\n\n\r\n# .PCD v.5\nVERSION .5\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n");
  const PcdError path_error = pcdError(path);
  ASSERT_TRUE(path_error.thrown) << "accepted a blank header line";
  EXPECT_EQ(path_error.line, 3u) << path_error.message;
}

// Issue #21, case 1: a binary_compressed PCD whose uncompressed size reads 0xFFFFFFF0 made PCL
// allocate 4 GB, then 8 GB. The two sizes are checked against the header and the file first.
TEST(CloudIoProbeFindings, ACompressedPcdCannotAskForMoreThanItsHeaderAndFileHold) {
  TempDir dir;
  std::ifstream in(sharedData("pcl-test/car6.pcd"), std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t sizes = bytes.find("binary_compressed\n") + 18;
  ASSERT_NE(bytes.find("binary_compressed\n"), std::string::npos);
  std::string huge = bytes;
  huge.replace(sizes + 4, 4, std::string("\xF0\xFF\xFF\xFF", 4));
  const PcdError e = pcdError(dir.write("huge.pcd", huge));
  ASSERT_TRUE(e.thrown);
  EXPECT_NE(e.message.find("uncompressed size 4294967280"), std::string::npos) << e.message;
  std::string long_claim = bytes;  // compressed size past the end of the file
  long_claim.replace(sizes, 4, std::string("\x00\x00\x00\x10", 4));
  EXPECT_THROW(loadCloud(dir.write("long.pcd", long_claim), Format::Pcd), InputError);
  EXPECT_GT(loadCloud(dir.write("good.pcd", bytes), Format::Pcd).size(), 1000u);  // the original still reads
}

// Issue #21, case 2: a PLY vertex count of 2^32 aborted inside PCL (exit 134).
TEST(CloudIoProbeFindings, APlyElementCountBeyondTheFileIsAnInputErrorNamingTheLine) {
  TempDir dir;
  const std::string body = "property float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n";
  for (const char* count : {"4294967296", "18446744073709551615", "4000000", "-1"}) {
    const std::string path =
        dir.write("b.ply", std::string("ply\nformat ascii 1.0\nelement vertex ") + count + "\n" + body);
    try {
      loadCloud(path, Format::Ply);
      ADD_FAILURE() << count << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(":3:"), std::string::npos) << e.what();
    }
  }
  const std::string one = dir.write("one.ply", "ply\nformat ascii 1.0\nelement vertex 1\n" + body);
  EXPECT_EQ(loadCloud(one, Format::Ply).size(), 1u);
  const auto r = landscape::test::runCli(
      "info " +
      dir.write("c.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 4294967296\n" + body));
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

// Issue #21, case 10: a sequence frame's VIEWPOINT of NaN or 1e30 was accepted as its pose.
TEST(CloudIoProbeFindings, AViewpointThatIsNoPoseIsAnInputErrorNamingTheLine) {
  TempDir dir;
  const std::string head =
      "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n";
  const std::string tail = "POINTS 1\nDATA ascii\n1 2 3\n";
  for (const char* viewpoint :
       {"nan 0 0 1 0 0 0", "1e30 0 0 1 0 0 0", "0 0 0 0.5 0 0 0", "0 0 0 1 0 0", "0 0 0 1 0 0 inf"}) {
    const PcdError e = pcdError(dir.write("v.pcd", head + "VIEWPOINT " + viewpoint + "\n" + tail));
    EXPECT_TRUE(e.thrown) << viewpoint;
    EXPECT_EQ(e.line, 8u) << viewpoint << ": " << e.message;
  }
  EXPECT_EQ(
      loadCloud(dir.write("ok.pcd", head + "VIEWPOINT 0.67 0 0.02 0.999998 0.0016 -0.0006 0.0014\n" + tail),
                Format::Pcd)
          .size(),
      1u);
}
