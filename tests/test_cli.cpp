// The `landscape` CLI end to end: info and convert on real data, and every bad-input case.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "core/atomic_output.h"
#include "core/spool.h"
#include "landscape/classifier/scan_classifier.h"
#include "landscape/core/error.h"
#include "landscape/core/labels.h"
#include "landscape/core/point_types.h"
#include "landscape/core/trajectory.h"
#include "landscape/io/log_reader.h"
#include "landscape/io/scan_cloud.h"
#include "landscape/registration/registration.h"
#include "test_support.h"

using namespace landscape;
using landscape::test::countEntries;
using landscape::test::runCli;
using landscape::test::sharedData;
using landscape::test::TempDir;
namespace fs = std::filesystem;

namespace {
nlohmann::json infoJson(const std::string& path) {
  const auto r = runCli("info --json - '" + path + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

std::string cmuScanLine(const std::string& ranges_tail = "", int beams = 180, const std::string& ts = "0.5") {
  std::string line = "L 0 0 0 25 0 0";
  for (int i = 0; i < beams; ++i) line += " 300";
  return line + ranges_tail + " " + ts + "\n";
}
}  // namespace

TEST(CliInfo, ReportsScanCountsAndBeams) {
  const auto cmu = infoJson(sharedData("cmu16833/robotdata1.log"));
  EXPECT_EQ(cmu["format"], "cmu");
  EXPECT_EQ(cmu["scans"], 713);
  EXPECT_EQ(cmu["beams_per_scan"]["max"], 180.0);
  EXPECT_GT(cmu["path_length_m"].get<double>(), 1.0);
  const auto intel = infoJson(sharedData("carmen-corrected/intel-corrected.log.gz"));
  EXPECT_EQ(intel["format"], "carmen");
  EXPECT_EQ(intel["scans"], 910);
  EXPECT_EQ(intel["beams_per_scan"]["min"], 180.0);
  EXPECT_EQ(intel["timestamp_regressions"], 4);
  const auto loop = infoJson(sharedData("dpslam-loop5/loop5.log"));
  EXPECT_EQ(loop["format"], "dpslam");
  EXPECT_EQ(loop["scans"], 551);
  EXPECT_EQ(loop["beams_per_scan"]["max"], 181.0);
  const auto koide = infoJson(sharedData("registration-pairs/koide/251370668.pcd"));
  EXPECT_EQ(koide["format"], "pcd");
  EXPECT_EQ(koide["scans"], 1);
  // a bare --json prints the JSON instead of the table
  const auto bare = runCli("info " + sharedData("dpslam-loop5/loop5.log") + " --json");
  ASSERT_EQ(bare.exit_code, 0) << bare.err;
  EXPECT_EQ(nlohmann::json::parse(bare.out)["scans"], 551);
}

TEST(CliInfo, PrintsATableAndWarnsOnOutOfOrderTime) {
  TempDir dir;
  const auto log = dir.write("t.log", cmuScanLine("", 180, "2.0") + cmuScanLine("", 180, "1.0"));
  const auto r = runCli("info " + log);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("scans"), std::string::npos);
  EXPECT_NE(r.err.find("t.log:2: timestamp"), std::string::npos) << r.err;
}

TEST(CliConvert, WritesOnePcdPerScanWithThePoseInViewpoint) {
  TempDir dir;
  const auto log_path = sharedData("cmu16833/robotdata4.log");
  const auto r = runCli("convert '" + log_path + "' --out " + dir.file("out") + " --merged");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto reader = openLog(log_path);
  Scan scan;
  std::size_t scans = 0, points = 0;
  while (reader->next(scan)) {
    char name[32];
    std::snprintf(name, sizeof name, "/%06zu.pcd", scan.index);
    pcl::PointCloud<BeamPoint> cloud;
    ASSERT_EQ(pcl::io::loadPCDFile(dir.file("out") + name, cloud), 0) << name;
    ASSERT_EQ(cloud.size(), scan.returnCount());
    EXPECT_NEAR(cloud.sensor_origin_.x(), scan.sensor.x, 1e-4);
    EXPECT_NEAR(cloud.sensor_origin_.y(), scan.sensor.y, 1e-4);
    EXPECT_NEAR(yawOf(cloud.sensor_orientation_), scan.sensor.theta, 1e-5);
    if (!cloud.empty()) {
      EXPECT_NEAR(std::hypot(cloud[0].x, cloud[0].y), scan.ranges[cloud[0].beam], 1e-4);
    }
    ++scans;
    points += cloud.size();
  }
  EXPECT_EQ(scans, 600u);
  pcl::PointCloud<pcl::PointXYZ> merged;
  ASSERT_EQ(pcl::io::loadPCDFile(dir.file("out/merged.pcd"), merged), 0);
  EXPECT_EQ(merged.size(), points);
  EXPECT_EQ(countEntries(dir.file("out")),
            602u);  // the frames and .landscape-outputs: no staging folder left behind
}

// ---- bad input: one sentence with file and line, exit code 2, no output left -------------
struct BadCase {
  const char* name;
  std::string content;
  std::string expected;  // part of the message, e.g. "bad.log:2:"
  std::string extra_args = "";
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class CliBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(CliBadInput, ExitsTwoNamingFileAndLineAndWritesNothing) {
  const BadCase& c = GetParam();
  TempDir dir;
  const auto path = dir.write("bad.log", c.content);
  const auto r = runCli("convert " + path + " --out " + dir.file("out") + " " + c.extra_args);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(c.expected), std::string::npos) << "stderr: " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one sentence: " << r.err;
  EXPECT_FALSE(fs::exists(dir.file("out"))) << "partial output (or the empty folder the run created) left";
  const auto info = runCli("info " + path + " " + c.extra_args);
  EXPECT_EQ(info.exit_code, 2);
}

const std::string kGoodLine = cmuScanLine();

INSTANTIATE_TEST_SUITE_P(
    Cases, CliBadInput,
    ::testing::Values(
        BadCase{"truncated_line", kGoodLine + kGoodLine.substr(0, 300) + "\n",
                "bad.log:2: L (laser) record has"},
        BadCase{"over_long_line", kGoodLine + cmuScanLine(" 300", 180),
                "bad.log:2: L (laser) record has 189 fields"},
        BadCase{"huge_line", kGoodLine + "O " + std::string(2 << 20, '1') + "\n",
                "bad.log:2: line longer than"},
        BadCase{"wrong_field_count", "O 1 2 3\n", "bad.log:1: O (odometry) record has 4 fields, expected 5"},
        BadCase{"not_a_number", kGoodLine + "O 1 2 abc 4\n",
                "bad.log:2: odometry value 'abc' is not a number"},
        BadCase{"nan", "O 1 2 nan 4\n", "bad.log:1: odometry value 'nan' is not finite"},
        BadCase{"inf", kGoodLine + "L 0 0 0 25 0 inf " + kGoodLine.substr(15),
                "bad.log:2: laser theta 'inf' is not finite"},
        BadCase{"negative_range", cmuScanLine(" -5", 179), "bad.log:1: negative range -5 at beam 179"},
        BadCase{"empty_file", "", "bad.log: empty file"},
        BadCase{"unknown_format", "hello world\n", "bad.log: unknown format"},
        BadCase{"binary_garbage", std::string("\x01\x02\x00\x7f garbage", 12),
                "bad.log: unknown binary format"},
        BadCase{"wrong_format_forced", kGoodLine, "bad.log:1: unknown record type 'L'", "--format dpslam"},
        BadCase{"carmen_wrong_count", "FLASER 3 1 1 0 0 0 0 0 0 h 0\n",
                "bad.log:1: FLASER record has 12 fields, expected 14"},
        BadCase{"time_goes_back", kGoodLine + cmuScanLine("", 180, "100") + cmuScanLine("", 180, "20"),
                "bad.log:3: timestamp 20 goes back 80 s"},
        BadCase{"huge_position", "L 1e300" + kGoodLine.substr(3),
                "bad.log:1: robot position 1e+298 m is out of range"},
        BadCase{"binary_forced", std::string("\x01\x02\x00\x7f garbage", 12), "bad.log:1: NUL byte",
                "--format cmu"},
        BadCase{"no_scans_in_forced_format", kGoodLine + kGoodLine, "bad.log: no laser scans in 2 lines",
                "--format carmen"}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return std::string(info.param.name); });

// The same bad logs through every command that reads one: the same one-line message, exit 2,
// and nothing left where the output would have gone.
TEST_P(CliBadInput, EveryCommandThatReadsALogExitsTwoAndLeavesNoOutput) {
  const BadCase& c = GetParam();
  TempDir dir;
  const auto path = dir.write("bad.log", c.content);
  std::string tum;
  for (int i = 0; i < 10; ++i) tum += std::to_string(i) + " 0 0 0 0 0 0 1\n";
  const auto trajectory = dir.write("t.tum", tum);
  struct Command {
    const char* name;
    std::string args;
  };
  const std::vector<Command> commands = {
      {"classify", "classify " + path + " --out " + dir.file("out/labels.csv")},
      {"slam", "slam " + path + " --out " + dir.file("out")},
      {"map", "map " + path + " --trajectory " + trajectory + " --out " + dir.file("out")},
      {"info", "info " + path + " --json " + dir.file("out/info.json")}};
  for (const Command& command : commands) {
    fs::remove_all(dir.file("out"));
    fs::create_directories(dir.file("out"));
    const auto r = runCli(command.args + " " + c.extra_args);
    EXPECT_EQ(r.exit_code, 2) << command.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << command.name << " stderr: " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << command.name << ", one sentence: " << r.err;
    EXPECT_EQ(countEntries(dir.file("out")), 0u) << command.name << ": partial output left";
  }
}

TEST(CliBadInputFiles, MissingFile) {
  const auto r = runCli("info /nonexistent/robot.log");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/nonexistent/robot.log: cannot open"), std::string::npos) << r.err;
}

TEST(CliBadInputFiles, EveryCommandNamesAMissingInput) {
  TempDir dir;
  const std::string missing = "/nonexistent/robot.log";
  const auto good = landscape::test::sourcePath("data/sample/sample.log");
  const auto tum = landscape::test::sourcePath("data/sample/sample.tum");
  for (const std::string& args :
       {"classify " + missing + " --out " + dir.file("l.csv"), "slam " + missing + " --out " + dir.file("o"),
        "map " + missing + " --trajectory " + tum + " --out " + dir.file("o"),
        "map " + good + " --trajectory " + missing + " --out " + dir.file("o"),
        "convert " + missing + " --out " + dir.file("o"), "register " + missing + " " + missing,
        "eval traj " + missing + " " + tum, "eval labels " + missing + " " + missing,
        "eval map " + missing + " " + missing, "simulate noise " + missing + " --out " + dir.file("n.log")}) {
    const auto r = runCli(args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find(missing + ": cannot open"), std::string::npos) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
  }
  EXPECT_EQ(countEntries(dir.path()), 0u) << "nothing written";
}

TEST(CliBadInputFiles, AFullDiskIsAnErrorForEveryFileOutput) {
  const auto sample = landscape::test::sourcePath("data/sample/sample.log");
  const auto tum = landscape::test::sourcePath("data/sample/sample.tum");
  for (const std::string& args :
       {"classify " + sample + " --out /dev/full", "info " + sample + " --json /dev/full",
        "eval traj " + tum + " " + tum + " --json /dev/full",
        "simulate noise " + sample + " --out /dev/full"}) {
    const auto r = runCli(args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find("/dev/full"), std::string::npos) << args << ": " << r.err;
    // written in place, never renamed over: as root a rename would replace the device
    EXPECT_TRUE(fs::is_character_file("/dev/full")) << args << " replaced /dev/full";
  }
}

TEST(CliBadInputFiles, ATruncatedGzipLogIsAnInputError) {
  TempDir dir;
  const auto gz = dir.file("cut.log.gz");
  ASSERT_EQ(std::system(("gzip -c " + landscape::test::sourcePath("data/sample/sample.log") +
                         " | head -c 20000 > " + gz)
                            .c_str()),
            0);
  for (const std::string command : {"info", "classify", "slam"}) {
    const auto r = runCli(command + " " + gz + (command == "info" ? "" : " --out " + dir.file("out")));
    EXPECT_EQ(r.exit_code, 2) << command << ": " << r.err;
    EXPECT_NE(r.err.find("cut.log.gz"), std::string::npos) << command << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir.file("out")) && countEntries(dir.file("out")) > 0)
        << command << ": partial output";
  }
}

TEST(CliBadInputFiles, UnwritableOutputFolder) {
  TempDir dir;
  const auto log = dir.write("ok.log", kGoodLine);
  const auto file = dir.write("a_file", "x");
  // A folder inside a regular file cannot be created, even by root.
  const auto r = runCli("convert " + log + " --out " + file + "/out");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cannot create the output folder"), std::string::npos) << r.err;
  const auto proc = runCli("convert " + log + " --out /proc/landscape-out");
  EXPECT_EQ(proc.exit_code, 2) << proc.err;
}

TEST(CliOutputs, ABareFileNameIsWrittenInTheWorkingFolder) {
  // `classify LOG --out labels.csv` failed with "cannot create the output folder" (the folder of
  // a bare name is empty, and create_directories("") is an error)
  TempDir dir;
  const fs::path before = fs::current_path();
  fs::current_path(dir.path());
  const auto r =
      runCli("classify " + sharedData("cmu16833/robotdata1.log") + " --out labels.csv --json run.json");
  fs::current_path(before);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(dir.file("labels.csv")));
  EXPECT_TRUE(fs::is_regular_file(dir.file("run.json")));
  EXPECT_EQ(countEntries(dir.path()), 2u);  // no staging file left behind
}

TEST(CliBadInputFiles, FullDiskForJson) {
  const auto r = runCli("info " + sharedData("dpslam-loop5/loop5.log") + " --json /dev/full");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/dev/full"), std::string::npos) << r.err;
}

TEST(CliBadInputFiles, UsageErrorsExitTwo) {
  EXPECT_EQ(runCli("convert").exit_code, 2);
  EXPECT_EQ(runCli("no-such-command").exit_code, 2);
  EXPECT_EQ(runCli("info x --format nonsense").exit_code, 2);
  EXPECT_EQ(runCli("--help").exit_code, 0);
}

// ---- classify ----------------------------------------------------------------------------------
TEST(CliClassify, LabelsEveryBeamOfTheBundledSampleWithSummaryAndPictures) {
  TempDir dir;
  const auto sample = landscape::test::sourcePath("data/sample/sample.log");
  const auto r = runCli("classify " + sample + " --out " + dir.file("labels.csv") + " --json " +
                        dir.file("s.json") + " --png " + dir.file("png") + " --png-count 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto labels = readLabels(dir.file("labels.csv"));
  ASSERT_EQ(labels.size(), 300u * 180u);
  for (std::size_t k = 0; k < labels.size(); k += 997) {
    EXPECT_EQ(labels[k].scan, k / 180);
    EXPECT_EQ(labels[k].beam, k % 180);
  }
  std::ifstream js(dir.file("s.json"));
  const auto j = nlohmann::json::parse(js);
  EXPECT_EQ(j["scans"], 300);
  EXPECT_GT(j["dynamic_fraction"].get<double>(), 0.005);
  EXPECT_TRUE(j["ms_per_scan"].contains("median"));
  EXPECT_EQ(countEntries(dir.file("png")), 3u);  // two pictures and .landscape-outputs
  const auto eval = runCli("eval labels " + dir.file("labels.csv") + " " +
                           landscape::test::sourcePath("data/sample/sample.labels.csv") + " --json -");
  ASSERT_EQ(eval.exit_code, 0) << eval.err;
  EXPECT_GT(nlohmann::json::parse(eval.out)["iou"].get<double>(), 0.8);
}

TEST(CliClassify, BadInputAndOptions) {
  TempDir dir;
  const auto bad = dir.write("bad.log", kGoodLine + "L 1 2\n");
  const auto r = runCli("classify " + bad + " --out " + dir.file("l.csv"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.log:2:"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.file("l.csv")));  // no half-written labels
  EXPECT_EQ(countEntries(dir.path()), 1u);
  EXPECT_EQ(runCli("classify " + bad + " --out " + dir.file("l.csv") + " --solver nope").exit_code, 2);
  EXPECT_EQ(runCli("classify " + bad + " --out " + dir.file("l.csv") + " --window 0").exit_code, 2);
  const auto help = runCli("classify --help");
  EXPECT_NE(help.out.find("--gate FLOAT=0.5"), std::string::npos) << help.out;  // defaults from the code
  EXPECT_NE(help.out.find("--window UINT=" + std::to_string(kDefaultWindow)), std::string::npos) << help.out;
}

// ---- register ----------------------------------------------------------------------------------
TEST(CliRegister, AlignsTheKoidePairWithinTheReferenceAndRejectsBadMatrices) {
  TempDir dir;
  const auto k = sharedData("registration-pairs/koide");
  const auto r = runCli("register " + k + "/251371071.pcd " + k +
                        "/251370668.pcd --method icp --voxel 0.25 --min-range 0.5 --json " +
                        dir.file("r.json") + " --out " + dir.file("aligned.pcd"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream js(dir.file("r.json"));
  const auto j = nlohmann::json::parse(js);
  const Eigen::Isometry3d reference = readTransform(k + "/T_target_source.txt");
  Eigen::Matrix4d T;
  for (int i = 0; i < 4; ++i)
    for (int c = 0; c < 4; ++c) T(i, c) = j["T_target_source"][i][c].get<double>();
  const Eigen::Isometry3d E = reference.inverse() * Eigen::Isometry3d(T);
  EXPECT_LT(E.translation().norm(), 0.05);
  EXPECT_LT(Eigen::AngleAxisd(E.rotation()).angle() * 180.0 / M_PI, 0.3);
  EXPECT_TRUE(fs::exists(dir.file("aligned.pcd")));
  const auto bad = dir.write("m.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0\n");
  const auto e = runCli("register " + k + "/251371071.pcd " + k + "/251370668.pcd --init " + bad);
  EXPECT_EQ(e.exit_code, 2);
  EXPECT_NE(e.err.find("m.txt:4: expected 16 numbers"), std::string::npos) << e.err;
}

// Issue #20 item 2: with its defaults, register gave 0.246 m / 0.89 deg on koide (its 5107 + 4964
// no-returns at the origin pinned it at the identity).
TEST(CliRegister, DefaultsAlignBothRealPairsWithinTheirReferences) {
  TempDir dir;
  const auto k = sharedData("registration-pairs/koide/"),
             c = sharedData("registration-pairs/libpointmatcher-car/");
  struct Pair {
    std::string source, target;
    Eigen::Isometry3d reference;
    double voxel;
  };
  for (const Pair& p :
       {Pair{k + "251371071.pcd", k + "251370668.pcd", readTransform(k + "T_target_source.txt"), 0.13},
        Pair{c + "car_cloud401.csv", c + "car_cloud400.csv",
             readTransform(c + "carCloudList.csv", "car_cloud401"), 0.23}}) {
    const auto r = runCli("register " + p.source + " " + p.target + " --json " + dir.file("r.json"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ifstream js(dir.file("r.json"));
    const auto j = nlohmann::json::parse(js);
    Eigen::Matrix4d T;
    for (int i = 0; i < 4; ++i)
      for (int col = 0; col < 4; ++col) T(i, col) = j["T_target_source"][i][col].get<double>();
    const Eigen::Isometry3d E = p.reference.inverse() * Eigen::Isometry3d(T);
    EXPECT_LT(E.translation().norm(), 0.05) << p.source;
    EXPECT_LT(Eigen::AngleAxisd(E.rotation()).angle() * 180.0 / M_PI, 0.3) << p.source;
    EXPECT_NEAR(j["voxel"].get<double>(), p.voxel, 1e-9) << p.source;  // 1/30 of the median range
  }
  const auto bad = runCli("register " + k + "251371071.pcd " + k + "251370668.pcd --voxel -1");
  EXPECT_EQ(bad.exit_code, 2);
}

// Issue #20 item 3: evo rejected intel's trajectory.tum (631 stamps step back), orebro's (all 0)
// and took loop5's invented stamps silently. Every TUM the project writes, read with evo's rules:
// 8 numeric columns, strictly increasing stamps, unit quaternions.
void expectEvoReadable(const std::string& path) {
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::string line;
  double last = -std::numeric_limits<double>::infinity();
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::vector<double> v;
    double x;
    while (fields >> x) v.push_back(x);
    ASSERT_TRUE(fields.eof()) << path << ": a column is no number: " << line;
    ASSERT_EQ(v.size(), 8u) << path << ": " << line;
    ASSERT_GT(v[0], last) << path << ": stamps not strictly increasing at row " << rows;
    last = v[0];
    EXPECT_NEAR(std::sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7]), 1.0, 1e-6)
        << path << ": " << line;
    ++rows;
  }
  EXPECT_GT(rows, 0u) << path;
}

TEST(CliTrajectories, EveryTumTheProjectWritesIsReadByEvosRules) {
  TempDir dir;
  const std::vector<std::pair<std::string, std::string>> logs = {
      {"intel", sharedData("slam-benchmark/intel.clf.gz")},
      {"intel-bag", sharedData("slam-benchmark/bags/intel.bag")},
      {"orebro", sharedData("carmen-corrected/orebro-corrected.log.gz")},
      {"loop5", sharedData("dpslam-loop5/loop5.log")},
      {"robotdata1", sharedData("cmu16833/robotdata1.log")}};
  for (const auto& [name, log] : logs) {
    const auto r = runCli("slam " + log + " --odometry-only --no-filter --no-png --out " + dir.file(name));
    ASSERT_EQ(r.exit_code, 0) << name << ": " << r.err;
    expectEvoReadable(dir.file(name + "/trajectory.tum"));
  }
  // the stamps that are not the log's say so once
  const auto orebro = runCli("slam " + logs[2].second +
                             " --odometry-only --no-filter --no-png --scan-rate 4 --out " + dir.file("o4"));
  EXPECT_NE(orebro.err.find("no usable timestamps"), std::string::npos) << orebro.err;
  EXPECT_EQ(readTum(dir.file("o4/trajectory.tum"))[4].t, 1.0);  // 4 scans a second
  // the summary's duration is that of the stamps written (it was the log's last minus first stamp:
  // 0 s on orebro, 2^32 s on infinite-corridor, whose stamps run from -208 to 4.29e9)
  const auto o4 = nlohmann::json::parse(std::ifstream(dir.file("o4/summary.json")));
  EXPECT_NEAR(o4["log_duration_s"].get<double>(), (o4["scans"].get<double>() - 1) / 4.0, 1e-9);
  const auto intel = nlohmann::json::parse(std::ifstream(dir.file("intel/summary.json")));
  EXPECT_EQ(intel["tum_stamps"]["reordered"], 631);
  // --trajectory-format kitti: also the KITTI poses layout, pose for pose
  const std::string sample = landscape::test::sourcePath("data/sample/sample.log");
  ASSERT_EQ(runCli("slam " + sample +
                   " --odometry-only --no-filter --no-png --trajectory-format kitti --out " + dir.file("kt"))
                .exit_code,
            0);
  const Trajectory tum = readTum(dir.file("kt/trajectory.tum"));
  std::ifstream kitti(dir.file("kt/trajectory.txt"));
  std::string row;
  std::size_t k = 0;
  for (; std::getline(kitti, row); ++k) {
    std::istringstream f(row);
    std::vector<double> m;
    double x;
    while (f >> x) m.push_back(x);
    ASSERT_EQ(m.size(), 12u) << row;
    ASSERT_LT(k, tum.size());
    EXPECT_NEAR(m[3], tum[k].pose.x, 1e-6);
    EXPECT_NEAR(m[7], tum[k].pose.y, 1e-6);
    EXPECT_NEAR(std::atan2(m[4], m[0]), tum[k].pose.theta, 1e-6);
  }
  EXPECT_EQ(k, tum.size());
  // 3D: simulated truth and a sequence's slam
  ASSERT_EQ(
      runCli("simulate lidar --scene street --frames 6 --rings 8 --columns 256 --out " + dir.file("seq"))
          .exit_code,
      0);
  const auto slam3 = runCli("slam " + dir.file("seq") + " --no-png --out " + dir.file("seq-slam"));
  ASSERT_EQ(slam3.exit_code, 0) << slam3.err;
  expectEvoReadable(dir.file("seq-slam/trajectory.tum"));
  ASSERT_EQ(runCli("simulate --scene sample --scans 30 --out " + dir.file("sim")).exit_code, 0);
  for (const auto& entry : fs::directory_iterator(dir.file("sim")))
    if (entry.path().extension() == ".tum") expectEvoReadable(entry.path().string());
}

// Issue #20 item 3: the 3D trajectory.tum was stamped with frame indices and relative to the first
// frame, while map.bt and the clouds are in the sequence frame.
TEST(CliTrajectories, A3DTrajectoryHasTheFramesStampsAndTheSequenceFrame) {
  TempDir dir;
  const auto r = runCli("slam " + sharedData("semantickitti-00/kitti") +
                        " --odometry-only --no-filter --no-png --out " + dir.file("k"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expectEvoReadable(dir.file("k/trajectory.tum"));
  const Trajectory3 t = readTum3(dir.file("k/trajectory.tum"));
  ASSERT_EQ(t.size(), 3u);
  const std::vector<double> times = {0.0, 0.1037359, 0.2073381};  // times.txt
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(t[i].t, times[i], 1e-6) << i;
  // DynamicMap frames carry no stamps: i / rate, said once
  ASSERT_EQ(
      runCli("simulate lidar --scene street --frames 3 --rings 8 --columns 256 --out " + dir.file("seq"))
          .exit_code,
      0);
  const auto d =
      runCli("slam " + dir.file("seq") + " --odometry-only --no-filter --no-png --out " + dir.file("d"));
  ASSERT_EQ(d.exit_code, 0) << d.err;
  EXPECT_NE(d.err.find("no time stamps"), std::string::npos) << d.err;
}

// Issue #20 item 5: intel printed 631 warning lines, every map write OctoMap's " done.", and
// `classify --out dir/x.csv` failed when dir did not exist.
TEST(CliMessages, RepeatedWarningsAreCountedOctoMapIsQuietAndFoldersAreMade) {
  TempDir dir;
  const auto info = runCli("info " + sharedData("slam-benchmark/intel.clf.gz"));
  ASSERT_EQ(info.exit_code, 0) << info.err;
  std::size_t lines = 0;
  for (char c : info.err) lines += c == '\n';
  EXPECT_EQ(lines, kWarningsShown + 1) << info.err;
  EXPECT_NE(info.err.find("628 more warnings like these"), std::string::npos) << info.err;
  const std::string sample = landscape::test::sourcePath("data/sample/sample.log");
  const auto slam = runCli("slam " + sample + " --no-png --out " + dir.file("slam"));
  ASSERT_EQ(slam.exit_code, 0) << slam.err;
  EXPECT_EQ(slam.err.find("done."), std::string::npos) << slam.err;
  const auto classify = runCli("classify " + sample + " --out " + dir.file("new/folder/labels.csv"));
  ASSERT_EQ(classify.exit_code, 0) << classify.err;
  EXPECT_TRUE(fs::exists(dir.file("new/folder/labels.csv")));
  // a run that fails leaves no folder behind
  const auto bad =
      runCli("classify " + dir.write("bad.log", "L 1 2\n") + " --out " + dir.file("never/labels.csv"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_FALSE(fs::exists(dir.file("never")));
}

// Issue #21, case 9: detecting the format of a pipe read its first 4 KiB away; the reader began
// mid-stream and blamed "record type '123'". A pipe needs --format, and then reads whole.
TEST(CliProbeFindings, APipeNeedsItsFormatAndIsThenReadWhole) {
  TempDir dir;
  const std::string sample = landscape::test::sourcePath("data/sample/sample.log");
  const std::string cli = LANDSCAPE_CLI;
  int status = std::system(("cat " + sample + " | " + cli + " classify /dev/stdin --out " +
                            dir.file("a.csv") + " 2> " + dir.file("err.txt") + " > /dev/null")
                               .c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  std::ifstream err(dir.file("err.txt"));
  const std::string text((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("give --format"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(dir.file("a.csv")));
  status = std::system(("cat " + sample + " | " + cli + " classify /dev/stdin --format cmu --out " +
                        dir.file("b.csv") + " > /dev/null")
                           .c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  ASSERT_EQ(runCli("classify " + sample + " --out " + dir.file("c.csv")).exit_code, 0);
  std::ifstream b(dir.file("b.csv")), c(dir.file("c.csv"));
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(b)), std::istreambuf_iterator<char>()),
            std::string((std::istreambuf_iterator<char>(c)), std::istreambuf_iterator<char>()));
}

// Issue #21: an output path that cannot be written failed only after the work (classify --json
// after the whole log). Every output is checked first: with a log that is bad at line 3, the
// error names the output, not the line.
TEST(CliProbeFindings, OutputPathsAreCheckedBeforeTheWork) {
  TempDir dir;
  const std::string bad_log = dir.write("bad.log", "O 0 0 0 0\nO 1 0 0 0.1\nL 1 2\n");
  const std::string unwritable = "/proc/landscape-no-such-folder/out.json";
  for (const std::string& command :
       {"classify " + bad_log + " --out " + dir.file("l.csv") + " --json " + unwritable,
        "info " + bad_log + " --json " + unwritable}) {
    const auto r = runCli(command);
    EXPECT_EQ(r.exit_code, 2) << command;
    EXPECT_NE(r.err.find(unwritable), std::string::npos) << command << ": " << r.err;
  }
  const auto k = sharedData("registration-pairs/koide/");
  const auto reg = runCli("register " + k + "251371071.pcd " + k + "251370668.pcd --json " + unwritable);
  EXPECT_EQ(reg.exit_code, 2);
  EXPECT_EQ(reg.out.find("T_target_source"), std::string::npos) << reg.out;  // no registration ran
  EXPECT_FALSE(fs::exists(dir.file("l.csv")));
}

// Issue #21, case 11: `info x > /dev/full` exited 0 having written nothing.
TEST(CliProbeFindings, AStandardOutputThatCannotBeWrittenIsExit2) {
  const std::string sample = landscape::test::sourcePath("data/sample/sample.log");
  for (const std::string options : {"", " --json -"}) {
    const int status = std::system(
        (std::string(LANDSCAPE_CLI) + " info " + sample + options + " > /dev/full 2> /dev/null").c_str());
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 2) << options;
  }
  const auto ok = landscape::test::runCli("info " + sample);
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

// Issue #21, case 10: --resolution 1e-9 gave an empty map with exit 0, 0.0001 ran for minutes.
TEST(CliProbeFindings, AMapResolutionOutsideOneCentimetreToTenMetresIsRefusedBeforeTheWork) {
  landscape::test::TempDir dir;
  const std::string sample = landscape::test::sourcePath("data/sample/sample.log");
  for (const char* r : {"1e-9", "0.0001", "0.009", "11", "nan"}) {
    const auto run = landscape::test::runCli("slam " + sample + " --no-png --resolution " + r + " --out " +
                                             dir.file("out"));
    EXPECT_EQ(run.exit_code, 2) << r;
    EXPECT_NE(run.err.find("--resolution"), std::string::npos) << run.err;
    EXPECT_FALSE(std::filesystem::exists(dir.file("out"))) << r;
  }
}

// Issue #21, case 6: stale outputs stayed mixed with new ones.
TEST(CliProbeFindings, AnOutFolderHoldsExactlyTheLastRunsProductsAndTheUsersFiles) {
  landscape::test::TempDir dir;
  const std::string sample = landscape::test::sourcePath("data/sample/sample.log"), out = dir.file("out");
  ASSERT_EQ(landscape::test::runCli("slam " + sample + " --ot --out " + out).exit_code, 0);
  ASSERT_TRUE(std::filesystem::exists(out + "/map.ot"));
  ASSERT_TRUE(std::filesystem::exists(out + "/map.png"));
  std::ofstream(out + "/notes.txt") << "mine\n";
  ASSERT_EQ(landscape::test::runCli("slam " + sample + " --no-png --out " + out).exit_code, 0);
  EXPECT_FALSE(std::filesystem::exists(out + "/map.ot"));
  EXPECT_FALSE(std::filesystem::exists(out + "/map.png"));
  EXPECT_TRUE(std::filesystem::exists(out + "/map.bt"));
  EXPECT_TRUE(std::filesystem::exists(out + "/notes.txt"));  // never deletes what it did not write
  // convert of a shorter log into a folder of a longer conversion keeps only its own frames
  const std::string frames = dir.file("frames");
  ASSERT_EQ(landscape::test::runCli("convert " + sample + " --out " + frames).exit_code, 0);
  const std::size_t all = landscape::test::countEntries(frames);
  const std::string head = dir.write("head.log", [&] {
    std::ifstream in(sample);
    std::string text, line;
    for (int i = 0; i < 40 && std::getline(in, line); ++i) text += line + "\n";
    return text;
  }());
  ASSERT_EQ(landscape::test::runCli("convert " + head + " --out " + frames).exit_code, 0);
  EXPECT_LT(landscape::test::countEntries(frames), all / 2);
}

// Issue #21, case 11: an input error left an empty --out folder; staging of a killed process
// stayed forever. Case 6: two runs into one folder must not mix.
TEST(CliProbeFindings, NoEmptyFolderNoStaleStagingAndOneRunPerFolder) {
  landscape::test::TempDir dir;
  const auto bad =
      landscape::test::runCli("slam " + dir.write("bad.log", "FLASER 3 1 1\n") + " --out " + dir.file("new"));
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("new")));
  // a staging folder and a temporary file of a process that is gone
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_EQ(::waitpid(child, nullptr, 0), child);
  const std::string out = dir.file("out"), dead = std::to_string(child);
  std::filesystem::create_directories(out + "/.partial-" + dead + "-0");
  std::ofstream(out + "/.partial-" + dead + "-0/map.pgm") << "P5";
  std::ofstream(out + "/.labels.csv.tmp-" + dead + "-0") << "scan";
  const std::string alive = std::to_string(::getpid());
  std::filesystem::create_directories(out + "/.partial-" + alive + "-99");  // a live owner's stays
  {
    StagedFolder first(out);
    EXPECT_FALSE(std::filesystem::exists(out + "/.partial-" + dead + "-0"));
    EXPECT_FALSE(std::filesystem::exists(out + "/.labels.csv.tmp-" + dead + "-0"));
    EXPECT_TRUE(std::filesystem::exists(out + "/.partial-" + alive + "-99"));
    EXPECT_THROW(StagedFolder second(out), OutputError);
    const auto busy = landscape::test::runCli(
        "slam " + landscape::test::sourcePath("data/sample/sample.log") + " --out " + out);
    EXPECT_EQ(busy.exit_code, 2);
    EXPECT_NE(busy.err.find("another landscape run"), std::string::npos) << busy.err;
  }
  StagedFolder again(out);  // released with the first
}

// Issue #18: `map`'s second pass reads the filter's decisions back from disk, so that its memory
// does not grow with the number of frames.
TEST(CodeSpool, GivesBackEveryRecordInOrderAndLeavesNoFile) {
  landscape::test::TempDir dir;
  const std::vector<std::vector<std::uint8_t>> records = {
      {}, {2}, {0, 1, 2, 3, 3}, std::vector<std::uint8_t>(1001, 1), {3, 0, 0, 0, 1, 2, 2, 1}};
  {
    CodeSpool spool(dir.path());
    for (const auto& r : records) spool.write(r);
    EXPECT_EQ(spool.records(), records.size());
    EXPECT_TRUE(std::filesystem::is_empty(dir.path()));  // unlinked while open
    spool.rewind();
    std::vector<std::uint8_t> back;
    for (const auto& r : records) {
      ASSERT_TRUE(spool.read(back));
      EXPECT_EQ(back, r);
    }
    EXPECT_FALSE(spool.read(back));
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
  EXPECT_THROW(CodeSpool(dir.file("missing")), OutputError);
}

// Issue #21, case 5: a full disk while writing a PCD was exit 1 ("internal error"), and messages
// named the staging path.
TEST(CliProbeFindings, AFullDiskWhileWritingAPcdIsExit2NamingTheFinalPath) {
  landscape::test::TempDir dir;
  const std::string koide = landscape::test::sharedData("registration-pairs/koide/");
  const auto limited = [&](const std::string& args) {
    const std::string command =
        "ulimit -f 50; " + std::string(LANDSCAPE_CLI) + " " + args + " > /dev/null 2> " + dir.file("err");
    const int status = std::system(("sh -c '" + command + "'").c_str());
    std::ifstream in(dir.file("err"));
    return std::make_pair(WIFEXITED(status) ? WEXITSTATUS(status) : -1,
                          std::string(std::istreambuf_iterator<char>(in), {}));
  };
  const auto reg = limited("register " + koide + "251370668.pcd " + koide + "251371071.pcd --out " +
                           dir.file("aligned.pcd"));
  EXPECT_EQ(reg.first, 2) << reg.second;
  EXPECT_NE(reg.second.find("aligned.pcd: cannot write PCD"), std::string::npos) << reg.second;
  EXPECT_FALSE(std::filesystem::exists(dir.file("aligned.pcd")));
  const auto conv = limited("convert " + landscape::test::sourcePath("data/sample/sample.log") +
                            " --merged --out " + dir.file("conv"));
  EXPECT_EQ(conv.first, 2) << conv.second;
  EXPECT_EQ(conv.second.find(".partial-"), std::string::npos) << conv.second;
  EXPECT_NE(conv.second.find("conv/merged.pcd"), std::string::npos) << conv.second;
  EXPECT_FALSE(std::filesystem::exists(dir.file("conv")));
}
