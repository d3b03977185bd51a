// The laser log readers on every matching file of ../shared/data, and on small made-up lines.
#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <fstream>
#include <string>

#include "landscape/core/error.h"
#include "landscape/io/log_reader.h"
#include "test_support.h"

using namespace landscape;
using landscape::test::sharedData;
using landscape::test::TempDir;

namespace {

struct ReadAll {
  std::size_t scans = 0;
  std::size_t min_beams = SIZE_MAX, max_beams = 0;
  std::size_t warnings = 0;
  LogStats stats;
  Scan first, last;
};

ReadAll readAll(const std::string& path, Format format = Format::Auto) {
  auto reader = openLog(path, format);
  ReadAll r;
  reader->setWarningHandler([&r](const std::string&) { ++r.warnings; });
  Scan scan;
  while (reader->next(scan)) {
    if (r.scans == 0) r.first = scan;
    r.last = scan;
    ++r.scans;
    r.min_beams = std::min(r.min_beams, scan.size());
    r.max_beams = std::max(r.max_beams, scan.size());
    for (std::size_t i = 0; i < scan.size(); ++i) {
      EXPECT_TRUE(std::isfinite(scan.ranges[i]));
      if (scan.hasReturn(i)) {
        EXPECT_LT(scan.ranges[i], scan.range_max) << path << " scan " << scan.index;
      }
    }
  }
  r.stats = reader->stats();
  return r;
}

double distance(const Pose2D& a, const Pose2D& b) { return std::hypot(a.x - b.x, a.y - b.y); }

}  // namespace

// ---- CMU ---------------------------------------------------------------------------------
struct CmuCase {
  const char* file;
  std::size_t scans;
};
void PrintTo(const CmuCase& c, std::ostream* os) { *os << c.file; }
class CmuLogs : public ::testing::TestWithParam<CmuCase> {};

TEST_P(CmuLogs, ReadsEveryScanInMetres) {
  const auto path = sharedData(std::string("cmu16833/") + GetParam().file);
  auto reader = openLog(path);
  EXPECT_EQ(reader->format(), Format::Cmu);
  Scan scan;
  std::size_t scans = 0;
  double previous_time = -1.0;
  while (reader->next(scan)) {
    ++scans;
    ASSERT_EQ(scan.size(), 180u);
    EXPECT_NEAR(scan.angle(0), -M_PI / 2, 1e-6);
    EXPECT_NEAR(scan.angle(179), -M_PI / 2 + 179 * M_PI / 180, 1e-5);
    // The laser sits 25 cm straight ahead of the robot centre (README); both poses are kept.
    EXPECT_NEAR(distance(scan.odometry, scan.sensor), kCmuLaserOffset, 0.01);
    EXPECT_NEAR(normalizeAngle(scan.sensor.theta - scan.odometry.theta), 0.0, 1e-9);
    const Pose2D ahead = compose(scan.odometry, {kCmuLaserOffset, 0.0, 0.0});
    EXPECT_NEAR(distance(ahead, scan.sensor), 0.0, 0.01);
    // Metres: Wean Hall ranges are below 81.83 m, and the odometry frame spans tens of metres.
    EXPECT_LT(std::abs(scan.odometry.x), 200.0);
    EXPECT_GE(scan.timestamp, previous_time);
    previous_time = scan.timestamp;
  }
  EXPECT_EQ(scans, GetParam().scans);
  EXPECT_GT(reader->stats().odometry_records, scans);
}

INSTANTIATE_TEST_SUITE_P(Real, CmuLogs,
                         ::testing::Values(CmuCase{"robotdata1.log", 713}, CmuCase{"robotdata2.log", 2251},
                                           CmuCase{"robotdata4.log", 600}));

TEST(CmuReader, ConvertsCentimetresAndMarksNoReturns) {
  TempDir dir;
  std::string line = "L 100 200 0.5 121.939564 211.985638 0.5";
  for (int i = 0; i < 180; ++i) line += (i == 7) ? " 8183" : " 250";
  line += " 1.25\n";
  const auto r = readAll(dir.write("a.log", "O 100 200 0.5 1.0\n" + line));
  ASSERT_EQ(r.scans, 1u);
  EXPECT_DOUBLE_EQ(r.first.odometry.x, 1.0);
  EXPECT_DOUBLE_EQ(r.first.odometry.y, 2.0);
  EXPECT_FLOAT_EQ(r.first.ranges[0], 2.5f);
  EXPECT_FALSE(r.first.hasReturn(7));
  EXPECT_EQ(r.first.returnCount(), 179u);
  EXPECT_DOUBLE_EQ(r.first.timestamp, 1.25);
  EXPECT_EQ(r.stats.odometry_records, 1u);
}

// ---- CARMEN ------------------------------------------------------------------------------
struct CarmenCase {
  const char* file;
  std::size_t scans;
  std::size_t beams;
  std::size_t timestamp_regressions;
};
void PrintTo(const CarmenCase& c, std::ostream* os) { *os << c.file; }
class CarmenLogs : public ::testing::TestWithParam<CarmenCase> {};

TEST_P(CarmenLogs, ReadsEveryFlaser) {
  const auto& c = GetParam();
  const auto r = readAll(sharedData(std::string("carmen-corrected/") + c.file));
  EXPECT_EQ(r.scans, c.scans);
  EXPECT_EQ(r.min_beams, c.beams);
  EXPECT_EQ(r.max_beams, c.beams);
  EXPECT_EQ(r.stats.timestamp_regressions, c.timestamp_regressions);
  EXPECT_EQ(r.warnings, c.timestamp_regressions);  // kept in file order, with a warning each
  // 180 degrees counterclockwise from -90 degrees.
  const double last = r.first.angle(r.first.size() - 1);
  const double span = last - r.first.angle(0) + ((c.beams % 2 == 0) ? r.first.angle_increment : 0.0);
  EXPECT_NEAR(r.first.angle(0), -M_PI / 2, 1e-6);
  EXPECT_NEAR(span, M_PI, 1e-4);
  EXPECT_GT(r.first.returnCount(), c.beams / 4);
}

INSTANTIATE_TEST_SUITE_P(Real, CarmenLogs,
                         ::testing::Values(CarmenCase{"acapulco-corrected.log.gz", 861, 181, 0},
                                           CarmenCase{"aces-corrected.log.gz", 440, 180, 0},
                                           CarmenCase{"belgioioso-corrected.log.gz", 395, 361, 0},
                                           CarmenCase{"csail-corrected.log.gz", 406, 361, 0},
                                           CarmenCase{"freiburg-079-corrected.log.gz", 4791, 360, 0},
                                           CarmenCase{"freiburg-campus-corrected.log.gz", 2008, 360, 0},
                                           CarmenCase{"infinite-corridor-corrected.log.gz", 1941, 180, 3},
                                           CarmenCase{"intel-corrected.log.gz", 910, 180, 4},
                                           CarmenCase{"orebro-corrected.log.gz", 237, 181, 0},
                                           CarmenCase{"seattle-corrected.log.gz", 241, 361, 0}));

TEST(CarmenReader, ReadsPlainTextLikeGzip) {
  TempDir dir;
  const std::string plain = dir.file("intel.log");
  {
    gzFile gz = gzopen(sharedData("carmen-corrected/intel-corrected.log.gz").c_str(), "rb");
    ASSERT_NE(gz, nullptr);
    std::ofstream out(plain);
    char buf[1 << 16];
    int n;
    while ((n = gzread(gz, buf, sizeof buf)) > 0) out.write(buf, n);
    gzclose(gz);
  }
  const auto a = readAll(plain);
  const auto b = readAll(sharedData("carmen-corrected/intel-corrected.log.gz"));
  EXPECT_EQ(a.scans, 910u);
  EXPECT_EQ(a.scans, b.scans);
  EXPECT_EQ(a.last.ranges, b.last.ranges);
}

TEST(CarmenReader, AppliesTheFrontLaserOffsetParam) {
  auto reader = openLog(sharedData("carmen-corrected/freiburg-079-corrected.log.gz"));
  Scan scan;
  ASSERT_TRUE(reader->next(scan));
  EXPECT_EQ(reader->params().at("robot_frontlaser_offset"), "-0.04");
  const Pose2D expected = compose(scan.odometry, {-0.04, 0.0, 0.0});
  EXPECT_NEAR(scan.sensor.x, expected.x, 1e-9);
  EXPECT_NEAR(scan.sensor.y, expected.y, 1e-9);
}

// Issue #21, case 3: a NaN laser offset passed the reader; slam then died inside std::vector,
// classify found no dynamic beam and convert wrote VIEWPOINT nan.
TEST(CarmenReader, ALaserParamThatIsNoUsableNumberIsAnInputErrorNamingTheLine) {
  TempDir dir;
  const std::string scan = "FLASER 3 1 1 1 0 0 0 0 0 0 1.0 host 1.0\n";
  for (const char* bad :
       {"PARAM robot_frontlaser_offset nan nohost 0", "PARAM robot_rearlaser_offset inf nohost 0",
        "PARAM robot_frontlaser_offset 1e30 nohost 0", "PARAM robot_frontlaser_offset 0.1x nohost 0",
        "PARAM robot_front_laser_max -5 nohost 0", "PARAM robot_front_laser_max nan nohost 0"}) {
    const std::string path = dir.write("p.log", "# a comment\n" + std::string(bad) + "\n" + scan);
    try {
      readAll(path);
      ADD_FAILURE() << bad << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.line(), 2u) << bad;
      EXPECT_NE(std::string(e.what()).find("PARAM robot_"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(readAll(dir.write("ok.log", "PARAM robot_frontlaser_offset -0.04 nohost 0\n" + scan)).scans, 1u);
  EXPECT_EQ(readAll(dir.write("other.log", "PARAM robot_name nan nohost 0\n" + scan)).scans,
            1u);  // not one the reader uses
  const auto r = landscape::test::runCli(
      "slam " + dir.write("n.log", "PARAM robot_frontlaser_offset nan nohost 0\n" + scan) + " --out " +
      dir.file("out"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

TEST(CarmenReader, ReadsRobotLaserWithItsOwnAnglesAndPose) {
  TempDir dir;
  // ROBOTLASER1 type start fov res max acc mode n r.. m e.. lx ly lth rx ry rth tv rv fs ss ta ts host lts
  std::string line = "ROBOTLASER1 0 -1.0 2.0 0.5 10.0 0.01 0 5 1 2 3 10.0 4 0";
  line += " 1.1 2.2 0.3 1.0 2.0 0.3 0 0 0 0 0 12.5 host 12.5\n";
  const auto r = readAll(dir.write("robot.log", "PARAM x 1 host 0\n" + line));
  ASSERT_EQ(r.scans, 1u);
  EXPECT_EQ(r.first.size(), 5u);
  EXPECT_FLOAT_EQ(r.first.angle(0), -1.0f);
  EXPECT_FLOAT_EQ(r.first.angle(4), 1.0f);
  EXPECT_FALSE(r.first.hasReturn(3));  // at maximum_range
  EXPECT_DOUBLE_EQ(r.first.sensor.x, 1.1);
  EXPECT_DOUBLE_EQ(r.first.odometry.y, 2.0);
  EXPECT_DOUBLE_EQ(r.first.timestamp, 12.5);
}

TEST(CarmenReader, RearLaserLooksBackwards) {
  TempDir dir;
  std::string line = "RLASER 4 1 1 1 1 5 6 0.0 5 6 0.0 3.0 host 3.0\n";
  const auto r = readAll(dir.write("rear.log", line));
  ASSERT_EQ(r.scans, 1u);
  EXPECT_NEAR(std::abs(r.first.sensor.theta), M_PI, 1e-9);
}

// ---- DP-SLAM ------------------------------------------------------------------------------
TEST(DpslamReader, ReadsLoop5) {
  const auto r = readAll(sharedData("dpslam-loop5/loop5.log"));
  EXPECT_EQ(r.scans, 551u);
  EXPECT_EQ(r.min_beams, 181u);
  EXPECT_EQ(r.max_beams, 181u);
  EXPECT_FALSE(r.stats.has_timestamps);
  EXPECT_EQ(r.stats.odometry_records, 551u);
  EXPECT_NEAR(r.first.angle(180), M_PI / 2, 1e-5);
  EXPECT_NEAR(distance(r.first.odometry, r.first.sensor), kDpslamLaserOffset, 1e-9);
  EXPECT_DOUBLE_EQ(r.last.timestamp, 550.0);  // the scan index stands in for time
}

TEST(DpslamReader, AcceptsMixedCaseKeywordsAndMarksNoReturns) {
  TempDir dir;
  const auto r =
      readAll(dir.write("m.log", "ODOMETRY 1 2 0\nlaser 3 1.0 8.191 8.19\nOdometry 1 2 0\nLaser 3 1 1 1\n"),
              Format::Dpslam);
  ASSERT_EQ(r.scans, 2u);
  EXPECT_EQ(r.first.returnCount(), 1u);
}

TEST(DpslamReader, RejectsLaserBeforeOdometry) {
  TempDir dir;
  EXPECT_THROW(readAll(dir.write("m.log", "Laser 3 1 1 1\n"), Format::Dpslam), InputError);
}

// ---- errors ---------------------------------------------------------------------------------
TEST(LogReaders, ErrorsNameFileAndLine) {
  TempDir dir;
  const std::string path = dir.write("bad.log", "O 1 2 3 4\nO 1 2 x 4\n");
  try {
    readAll(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2u);
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(std::string(e.what()).find("not a number"), std::string::npos) << e.what();
  }
}
