// Metrics on small hand-made cases with known answers; map and trajectory file formats.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>

#include "landscape/core/error.h"
#include "landscape/core/labels.h"
#include "landscape/core/trajectory.h"
#include "landscape/eval/evaluation.h"
#include "landscape/io/cloud_io.h"
#include "landscape/viz/image.h"
#include "test_support.h"

using namespace landscape;
using landscape::test::runCli;
using landscape::test::sharedData;
using landscape::test::TempDir;

namespace {
std::vector<LabelRow> rows(const std::vector<Label>& labels) {
  std::vector<LabelRow> out;
  for (std::size_t i = 0; i < labels.size(); ++i)
    out.push_back({0, static_cast<std::uint32_t>(i), labels[i], i + 2});
  return out;
}
constexpr Label S = Label::Static, D = Label::Dynamic, I = Label::Invalid;

/// A 10 m x 6 m room with a 2 m wall segment inside, 5 cm cells, walls one cell thick.
OccupancyGrid room() {
  OccupancyGrid g(200, 120, 0.05, {-1.0, -2.0}, 0.0f);
  for (int c = 0; c < g.width; ++c) g.at(c, 0) = g.at(c, g.height - 1) = 1.0f;
  for (int r = 0; r < g.height; ++r) g.at(0, r) = g.at(g.width - 1, r) = 1.0f;
  for (int r = 20; r < 60; ++r) g.at(70, r) = 1.0f;
  for (int c = 120; c < 170; ++c) g.at(c, 80) = 1.0f;
  return g;
}

/// Re-rasterises `g`'s occupied cells after the rigid transform T (same geometry otherwise).
OccupancyGrid moved(const OccupancyGrid& g, const Pose2D& T) {
  OccupancyGrid out(g.width + 80, g.height + 80, g.resolution, g.origin - Eigen::Vector2d(2.0, 2.0), 0.0f);
  for (int r = 0; r < g.height; ++r)
    for (int c = 0; c < g.width; ++c) {
      if (g.at(c, r) < 0.5f) continue;
      for (double dx : {-0.25, 0.25})
        for (double dy : {-0.25, 0.25}) {
          const Eigen::Vector2d p = g.centre(c, r) + g.resolution * Eigen::Vector2d(dx, dy);
          const Pose2D q = compose(T, {p.x(), p.y(), 0});
          const Eigen::Vector2i cell = out.cellOf({q.x, q.y});
          if (out.inside(cell.x(), cell.y())) out.at(cell.x(), cell.y()) = 1.0f;
        }
    }
  return out;
}
}  // namespace

TEST(LabelMetrics, KnownCounts) {
  //                     TP TP TP FN FP TN TN TN TN excluded
  const auto truth = rows({D, D, D, D, S, S, S, S, S, I});
  const auto pred = rows({D, D, D, S, D, S, S, I, S, D});
  const LabelMetrics m = evaluateLabels(pred, truth, "pred.csv", "gt.csv");
  EXPECT_EQ(m.true_positive, 3u);
  EXPECT_EQ(m.false_negative, 1u);
  EXPECT_EQ(m.false_positive, 1u);
  EXPECT_EQ(m.true_negative, 4u);
  EXPECT_EQ(m.excluded, 1u);
  EXPECT_DOUBLE_EQ(m.precision, 0.75);
  EXPECT_DOUBLE_EQ(m.recall, 0.75);
  EXPECT_DOUBLE_EQ(m.f1, 0.75);
  EXPECT_DOUBLE_EQ(m.iou, 0.6);
  EXPECT_DOUBLE_EQ(m.static_accuracy, 0.8);
  EXPECT_DOUBLE_EQ(m.predicted_dynamic_rate, 4.0 / 9.0);
  EXPECT_DOUBLE_EQ(m.true_dynamic_rate, 4.0 / 9.0);
}

TEST(LabelMetrics, NothingDynamicAnywhereIsPerfect) {
  const LabelMetrics m = evaluateLabels(rows({S, S, I}), rows({S, S, S}), "p", "g");
  EXPECT_DOUBLE_EQ(m.iou, 1.0);
  EXPECT_DOUBLE_EQ(m.precision, 1.0);
  EXPECT_DOUBLE_EQ(m.predicted_dynamic_rate, 0.0);
}

TEST(LabelMetrics, MissingAndExtraRowsAreErrorsWithTheirLine) {
  auto truth = rows({S, S, S});
  auto pred = rows({S, S});
  try {
    evaluateLabels(pred, truth, "p.csv", "g.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "g.csv");
    EXPECT_EQ(e.line(), 4u);
    EXPECT_NE(std::string(e.what()).find("missing from p.csv"), std::string::npos);
  }
  pred = rows({S, S, S, S});
  EXPECT_THROW(evaluateLabels(pred, truth, "p.csv", "g.csv"), InputError);
}

TEST(LabelsReader, StreamsOneScanAtATimeAndNamesTheLineOfAnOutOfOrderRow) {
  TempDir dir;
  const auto good =
      dir.write("l.csv", "scan,beam,label\n0,0,static\n0,1,dynamic\n1,0,invalid\n1,1,static\n1,2,dynamic\n");
  LabelsReader reader(good);
  std::uint32_t scan = 99;
  std::vector<Label> labels;
  ASSERT_TRUE(reader.next(scan, labels));
  EXPECT_EQ(scan, 0u);
  EXPECT_EQ(labels, (std::vector<Label>{Label::Static, Label::Dynamic}));
  ASSERT_TRUE(reader.next(scan, labels));
  EXPECT_EQ(scan, 1u);
  EXPECT_EQ(labels, (std::vector<Label>{Label::Invalid, Label::Static, Label::Dynamic}));
  EXPECT_FALSE(reader.next(scan, labels));
  auto lineOfError = [&](const std::string& text) -> std::size_t {
    LabelsReader r(dir.write("bad.csv", text));
    try {
      while (r.next(scan, labels)) {
      }
    } catch (const InputError& e) {
      return e.line();
    }
    return 0;
  };
  EXPECT_EQ(lineOfError("scan,beam,label\n0,0,static\n0,2,static\n"), 3u);              // beam skipped
  EXPECT_EQ(lineOfError("scan,beam,label\n0,0,static\n1,0,static\n0,1,static\n"), 4u);  // scan split
  EXPECT_EQ(lineOfError("scan,beam,label\n0,0,moving\n"), 2u);                          // unknown label
  EXPECT_THROW(LabelsReader(dir.write("h.csv", "scan,label\n")), InputError);
}

TEST(TrajectoryMetrics, AlignmentRecoversAKnownRotationAndShift) {
  Trajectory truth, pred;
  const Pose2D T{3.0, -2.0, 30.0 * M_PI / 180.0};
  for (int i = 0; i < 200; ++i) {
    const double t = 0.1 * i;
    const Pose2D p{2.0 * std::cos(0.2 * t) + 0.1 * t, std::sin(0.3 * t), 0.3 * t};
    truth.push_back({t, p});
    pred.push_back({t, compose(T, p)});
  }
  const TrajectoryMetrics m = evaluateTrajectory(pred, truth, true);
  EXPECT_EQ(m.matched, 200u);
  EXPECT_LT(m.ate_rmse, 1e-9);
  const Pose2D back = compose(m.alignment, T);  // alignment = T^-1
  EXPECT_NEAR(back.x, 0.0, 1e-9);
  EXPECT_NEAR(back.y, 0.0, 1e-9);
  EXPECT_NEAR(back.theta, 0.0, 1e-9);
  EXPECT_GT(evaluateTrajectory(pred, truth, false).ate_rmse, 1.0);
}

TEST(TrajectoryMetrics, KnownShiftAndScaleErrors) {
  Trajectory truth, shifted, stretched;
  for (int i = 0; i <= 100; ++i) {
    truth.push_back({0.1 * i, {0.1 * i, 0.0, 0.0}});
    shifted.push_back({0.1 * i + 0.001, {0.1 * i + 1.0, 0.0, 0.0}});  // timestamps within max dt
    stretched.push_back({0.1 * i, {0.11 * i, 0.0, 0.0}});
  }
  const TrajectoryMetrics a = evaluateTrajectory(shifted, truth, false);
  EXPECT_NEAR(a.ate_rmse, 1.0, 1e-9);
  EXPECT_NEAR(a.ate_max, 1.0, 1e-9);
  EXPECT_NEAR(a.rpe[0].translation_rmse, 0.0, 1e-9);
  const TrajectoryMetrics b = evaluateTrajectory(stretched, truth, true);
  ASSERT_EQ(b.rpe.size(), 2u);
  EXPECT_NEAR(b.rpe[0].delta, 1.0, 1e-12);
  EXPECT_NEAR(b.rpe[0].translation_rmse, 0.1, 1e-6);  // 1 m of truth is 1.1 m predicted
  EXPECT_NEAR(b.rpe[1].translation_rmse, 0.5, 1e-6);
  EXPECT_GT(b.rpe[1].pairs, 0u);
}

TEST(MapMetrics, IdenticalMapsAndGhosts) {
  const OccupancyGrid ref = room();
  const MapMetrics same = evaluateMap(ref, ref, kMapTolerance, false);
  EXPECT_DOUBLE_EQ(same.precision, 1.0);
  EXPECT_DOUBLE_EQ(same.recall, 1.0);
  EXPECT_EQ(same.ghosts, 0u);
  OccupancyGrid ghosted = ref;
  std::size_t added = 0;
  for (int r = 100; r < 110; ++r)
    for (int c = 30; c < 40; ++c, ++added) ghosted.at(c, r) = 1.0f;  // a ghost trail in free space
  const MapMetrics g = evaluateMap(ghosted, ref, kMapTolerance, false);
  EXPECT_EQ(g.ghosts, added);
  EXPECT_NEAR(g.ghost_fraction, static_cast<double>(added) / g.predicted_occupied, 1e-12);
  EXPECT_DOUBLE_EQ(g.recall, 1.0);
  EXPECT_NEAR(g.precision, 1.0 - g.ghost_fraction, 1e-12);
}

TEST(MapMetrics, AlignmentSearchRecoversAKnownRotationAndShift) {
  const OccupancyGrid ref = room();
  const Pose2D T{1.5, -0.7, 20.0 * M_PI / 180.0};
  const OccupancyGrid pred = moved(ref, T);
  const MapMetrics m = evaluateMap(pred, ref, kMapTolerance, true);
  const Pose2D back = compose(m.alignment, T);  // should be the identity
  EXPECT_NEAR(back.x, 0.0, 0.05);
  EXPECT_NEAR(back.y, 0.0, 0.05);
  EXPECT_NEAR(back.theta * 180.0 / M_PI, 0.0, 0.5);
  EXPECT_GT(m.precision, 0.97);
  EXPECT_GT(m.recall, 0.97);
  EXPECT_LT(evaluateMap(pred, ref, kMapTolerance, false).precision, 0.5);
}

namespace {
/// The room with one unknown cell, written as `dir/room.pgm` + `dir/room.yaml`.
OccupancyGrid writtenRoom(const TempDir& dir) {
  OccupancyGrid g = room();
  g.at(5, 5) = OccupancyGrid::kUnknown;
  writeMapServer(g, dir.file("room"));
  return g;
}

/// Every cell of `a` has the class (occupied, free, unknown) of the same cell of `b`.
void expectSameCells(const OccupancyGrid& a, const OccupancyGrid& b) {
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  for (int r = 0; r < b.height; ++r)
    for (int c = 0; c < b.width; ++c) ASSERT_EQ(classify(a.at(c, r)), classify(b.at(c, r))) << c << "," << r;
}
}  // namespace

TEST(MapIo, MapServerRoundTrip) {
  TempDir dir;
  const OccupancyGrid g = writtenRoom(dir);
  const OccupancyGrid back = readMapServer(dir.file("room.yaml"));
  expectSameCells(back, g);
  EXPECT_DOUBLE_EQ(back.resolution, g.resolution);
  EXPECT_NEAR(back.origin.x(), g.origin.x(), 1e-12);
  EXPECT_NEAR(back.origin.y(), g.origin.y(), 1e-12);
  // map_server semantics: a negated scale map reads v / 255 as occupancy.
  dir.write("n.pgm", std::string("P2\n2 1\n255\n0 255\n"));
  dir.write("n.yaml", "image: n.pgm\nresolution: 0.1\norigin: [1.0, 2.0, 0.0]\nnegate: 1\nmode: scale\n");
  const OccupancyGrid n = readMapServer(dir.file("n.yaml"));
  EXPECT_FLOAT_EQ(n.at(0, 0), 0.0f);
  EXPECT_FLOAT_EQ(n.at(1, 0), 1.0f);
  dir.write("bad.yaml", "image: n.pgm\nresolution: -1\norigin: [0, 0, 0]\n");
  try {
    readMapServer(dir.file("bad.yaml"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2u);
  }
}

// Issue #20 item 4: eval map rejected two valid map_server inputs, a block-list origin and a PNG.
TEST(MapIo, ReadsBlockListOriginsAndPngImagesAsMapServerDoes) {
  TempDir dir;
  const OccupancyGrid g = writtenRoom(dir);
  // the same image as a colour PNG: map_server averages the channels
  const OccupancyGrid pgm = readMapServer(dir.file("room.yaml"));
  Image png(g.width, g.height);
  for (int r = 0; r < g.height; ++r)
    for (int c = 0; c < g.width; ++c) {
      const float v = g.at(c, r);
      const std::uint8_t grey = v == OccupancyGrid::kUnknown ? 205 : v > 0.5f ? 0 : 254;
      png.set(c, g.height - 1 - r,
              {grey, static_cast<std::uint8_t>(grey == 205 ? 200 : grey),
               static_cast<std::uint8_t>(grey == 205 ? 210 : grey)});
    }
  png.writePng(dir.file("room.png"));
  dir.write("block.yaml",
            "# a block list and quotes\nimage: \"room.png\"\nresolution: " + std::to_string(g.resolution) +
                "\norigin:\n  - " + std::to_string(g.origin.x()) + "\n  - " + std::to_string(g.origin.y()) +
                "\n  - 0.0\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n");
  const OccupancyGrid back = readMapServer(dir.file("block.yaml"));
  expectSameCells(back, pgm);
  EXPECT_NEAR(back.origin.x(), g.origin.x(), 1e-6);
  // bad YAML: one error naming the line
  dir.write("broken.yaml", "image: room.png\nresolution: [0.05\n");
  EXPECT_THROW(readMapServer(dir.file("broken.yaml")), InputError);
  dir.write("origin2.yaml", "image: room.png\nresolution: 0.05\norigin:\n  - 1\n  - 2\n");
  try {
    readMapServer(dir.file("origin2.yaml"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 4u) << e.what();
  }
}

TEST(MapIo, ReadsTheWeanMap) {
  const OccupancyGrid wean = readWeanMap(sharedData("cmu16833/wean.dat.gz"));
  EXPECT_EQ(wean.width, 800);
  EXPECT_EQ(wean.height, 800);
  EXPECT_DOUBLE_EQ(wean.resolution, 0.1);
  std::size_t known = 0, mostly_free = 0;
  for (float v : wean.cells) {
    if (v < 0) continue;
    ++known;
    mostly_free += v <= 0.5f;  // occupancy = 1 - P(free)
  }
  EXPECT_NEAR(static_cast<double>(mostly_free) / known, 0.85, 0.02);  // README: 85 % of known cells
}

TEST(TumIo, RoundTripAndErrors) {
  TempDir dir;
  const Trajectory t = {{0.0, {0, 0, 0}}, {0.2, {1.5, -2.25, 2.5}}, {0.4, {3.0, 1.0, -3.0}}};
  writeTum(dir.file("t.tum"), t);
  const Trajectory back = readTum(dir.file("t.tum"));
  ASSERT_EQ(back.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(back[i].t, t[i].t, 1e-6);
    EXPECT_NEAR(back[i].pose.x, t[i].pose.x, 1e-6);
    EXPECT_NEAR(normalizeAngle(back[i].pose.theta - t[i].pose.theta), 0.0, 1e-6);
  }
  EXPECT_THROW(readTum(dir.write("b.tum", "0 1 2 3\n")), InputError);
}

TEST(EvalCli, SimulatedGroundTruthAgainstItself) {
  TempDir dir;
  ASSERT_EQ(runCli("simulate --scene sample --scans 60 --out " + dir.path()).exit_code, 0);
  const auto labels = runCli("eval labels " + dir.file("sample.labels.csv") + " " +
                             dir.file("sample.labels.csv") + " --json -");
  ASSERT_EQ(labels.exit_code, 0) << labels.err;
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(labels.out)["iou"].get<double>(), 1.0);
  const auto traj =
      runCli("eval traj " + dir.file("sample.tum") + " " + dir.file("sample.tum") + " --json -");
  ASSERT_EQ(traj.exit_code, 0) << traj.err;
  EXPECT_LT(nlohmann::json::parse(traj.out)["ate_rmse_m"].get<double>(), 1e-6);
  const auto map =
      runCli("eval map " + dir.file("sample.map.yaml") + " " + dir.file("sample.map.yaml") + " --json -");
  ASSERT_EQ(map.exit_code, 0) << map.err;
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(map.out)["occupied_precision"].get<double>(), 1.0);
  // a truncated prediction names the first missing row
  dir.write("short.csv", "scan,beam,label\n0,0,static\n");
  const auto bad = runCli("eval labels " + dir.file("short.csv") + " " + dir.file("sample.labels.csv"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("sample.labels.csv:3: row scan 0 beam 1 is missing"), std::string::npos) << bad.err;
  const auto table = runCli("eval traj " + dir.file("sample.tum") + " " + dir.file("sample.tum"));
  EXPECT_NE(table.out.find("ATE RMSE"), std::string::npos);
}

namespace {
/// A 1 m x 1 m wall of points 2 cm apart at x = `x`.
std::vector<Eigen::Vector3f> wall(float x) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 50; ++i)
    for (int j = 0; j < 50; ++j) pts.emplace_back(x, 0.02f * i, 0.02f * j);
  return pts;
}
}  // namespace

TEST(DynamicMapMetrics, KnownKeptAndRemovedCounts) {
  // truth: a static wall at x = 0 (2500 points) and a "person" wall at x = 2 (2500 dynamic)
  std::vector<Eigen::Vector3f> truth = wall(0.0f), person = wall(2.0f);
  std::vector<bool> dynamic(truth.size(), false);
  truth.insert(truth.end(), person.begin(), person.end());
  dynamic.resize(truth.size(), true);
  // output: the static wall shifted by 3.5 cm (still within 5 cm: kept) but only its lower half,
  // and a fifth of the person (not removed)
  std::vector<Eigen::Vector3f> output;
  for (const auto& p : wall(0.035f))
    if (p.z() < 0.49f) output.push_back(p);
  for (std::size_t i = 0; i < person.size(); i += 5) output.push_back(person[i]);
  const DynamicMapMetrics m = evaluateDynamicMap(output, truth, dynamic);
  EXPECT_EQ(m.static_points, 2500u);
  EXPECT_EQ(m.dynamic_points, 2500u);
  // the upper half's first row (z = 0.50) is 4.0 cm from the output's last row: kept too; the
  // next (z = 0.52) 5.3 cm: removed
  EXPECT_EQ(m.kept_static, 50u * 26u);
  // the kept fifth are the columns j = 0, 5, ..., 45 of each row (2 cm apart): a person point is
  // at most 4 cm from one, except the columns 48 and 49 (6 and 8 cm from 45): 2 x 50 removed
  EXPECT_EQ(m.removed_dynamic, 100u);
  EXPECT_NEAR(m.sa, 52.0, 1e-9);
  EXPECT_NEAR(m.da, 4.0, 1e-9);
  EXPECT_NEAR(m.aa, std::sqrt(52.0 * 4.0), 1e-9);
  EXPECT_NEAR(m.ha, 2.0 * 52.0 * 4.0 / 56.0, 1e-9);
  // the perfect answer and the empty answer
  const DynamicMapMetrics perfect = evaluateDynamicMap(wall(0.0f), truth, dynamic);
  EXPECT_NEAR(perfect.sa, 100.0, 1e-9);
  EXPECT_NEAR(perfect.da, 100.0, 1e-9);
  EXPECT_NEAR(perfect.aa, 100.0, 1e-9);
  EXPECT_NEAR(perfect.ha, 100.0, 1e-9);
  const DynamicMapMetrics empty = evaluateDynamicMap({}, truth, dynamic);
  EXPECT_NEAR(empty.sa, 0.0, 1e-9);
  EXPECT_NEAR(empty.da, 100.0, 1e-9);
  // a 6 cm shift is beyond the distance: nothing kept
  EXPECT_EQ(evaluateDynamicMap(wall(0.06f), truth, dynamic).kept_static, 0u);
  // issue #21, case 8: 0 / 0 is no score (it was 100)
  const DynamicMapMetrics no_dynamic =
      evaluateDynamicMap(wall(0.0f), wall(0.0f), std::vector<bool>(2500, false));
  EXPECT_NEAR(no_dynamic.sa, 100.0, 1e-9);
  EXPECT_TRUE(std::isnan(no_dynamic.da));
  EXPECT_TRUE(std::isnan(no_dynamic.aa));
  EXPECT_TRUE(std::isnan(evaluateDynamicMap(wall(0.0f), {}, {}).aa));
}

TEST(DynamicMapMetrics, TheCliReadsPcdsAndNeedsTheGroundTruthsIntensity) {
  TempDir dir;
  Cloud truth, output, plain;
  for (const auto& p : wall(0.0f)) {
    BeamPoint b;
    b.x = p.x(), b.y = p.y(), b.z = p.z(), b.intensity = 0.0f, b.beam = 0;
    truth.push_back(b);
    output.push_back(b);
  }
  for (const auto& p : wall(2.0f)) {
    BeamPoint b;
    b.x = p.x(), b.y = p.y(), b.z = p.z(), b.intensity = 1.0f, b.beam = 0;
    truth.push_back(b);
  }
  savePcdAtomic(dir.file("gt_cloud.pcd"), truth);
  savePcdAtomic(dir.file("out.pcd"), output);
  const auto r =
      runCli("eval dynamic-map " + dir.file("out.pcd") + " " + dir.file("gt_cloud.pcd") + " --json -");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j["sa"].get<double>(), 100.0);
  EXPECT_DOUBLE_EQ(j["da"].get<double>(), 100.0);
  EXPECT_EQ(j["dynamic_points"], 2500);
  // issue #21, case 8: an empty ground truth, or NaN labels, are input errors naming the file;
  // a ground truth without dynamic points leaves DA undefined (null), not 100
  savePcdAtomic(dir.file("empty.pcd"), Cloud{});
  const auto empty = runCli("eval dynamic-map " + dir.file("out.pcd") + " " + dir.file("empty.pcd"));
  EXPECT_EQ(empty.exit_code, 2) << empty.err;
  EXPECT_NE(empty.err.find("empty.pcd"), std::string::npos) << empty.err;
  Cloud nan_labels = truth;
  for (auto& p : nan_labels) p.intensity = std::numeric_limits<float>::quiet_NaN();
  savePcdAtomic(dir.file("nan.pcd"), nan_labels);
  const auto nan = runCli("eval dynamic-map " + dir.file("out.pcd") + " " + dir.file("nan.pcd"));
  EXPECT_EQ(nan.exit_code, 2) << nan.err;
  EXPECT_NE(nan.err.find("not a number"), std::string::npos) << nan.err;
  Cloud all_static = truth;
  for (auto& p : all_static) p.intensity = 0.0f;
  savePcdAtomic(dir.file("static.pcd"), all_static);
  const auto undefined =
      runCli("eval dynamic-map " + dir.file("out.pcd") + " " + dir.file("static.pcd") + " --json -");
  ASSERT_EQ(undefined.exit_code, 0) << undefined.err;
  EXPECT_TRUE(nlohmann::json::parse(undefined.out)["da"].is_null()) << undefined.out;
  const auto text = runCli("eval dynamic-map " + dir.file("out.pcd") + " " + dir.file("static.pcd"));
  EXPECT_NE(text.out.find("undefined (no dynamic point"), std::string::npos) << text.out;
  // a ground truth without intensity cannot say what is dynamic
  const std::string csv = dir.write("gt.csv", "x,y,z\n0,0,0\n1,1,1\n");
  const auto bad = runCli("eval dynamic-map " + dir.file("out.pcd") + " " + csv);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("gt.csv: the ground-truth map has no intensity field"), std::string::npos)
      << bad.err;
}

namespace {
/// `tum` with every pose moved by a fixed pseudo-random offset (up to +-`shift` m, +-`turn` rad).
std::string jitteredTum(const std::string& tum, double shift, double turn) {
  Trajectory t = readTum(tum);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (StampedPose& p : t) p.pose = compose(p.pose, {shift * u(rng), shift * u(rng), turn * u(rng)});
  const std::string out = tum + ".jitter.tum";
  writeTum(out, t);
  return out;
}
}  // namespace

TEST(RevisitFit, TheTrueTrajectoryFitsTheRevisitsBetterThanAJitteredOne) {
  TempDir dir;
  // the scene without people: the robot drives its corridor back and forth (revisits)
  ASSERT_EQ(runCli("simulate --scene static --out " + dir.path()).exit_code, 0);
  const std::string truth = dir.file("static.tum"), jittered = jitteredTum(truth, 0.03, 0.01);
  const auto run =
      runCli("eval revisit-fit " + dir.file("static.log") + " " + truth + " " + jittered + " --json -");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  const std::size_t pairs = j["pairs"].get<std::size_t>();
  ASSERT_GE(pairs, 100u);
  const auto& t = j["trajectories"];
  const double true_residual = t[0]["residual_m"].get<double>(),
               jittered_residual = t[1]["residual_m"].get<double>();
  // the simulated ranges carry about 1 cm of noise: the truth scores near that, the jitter well above
  EXPECT_LT(true_residual, 0.012);
  EXPECT_GT(jittered_residual, 1.5 * true_residual);
  EXPECT_GE(t[0]["best_pairs"].get<std::size_t>(), pairs * 9 / 10);
  EXPECT_EQ(t[0]["best_pairs"].get<std::size_t>() + t[1]["best_pairs"].get<std::size_t>(), pairs);
}

TEST(RevisitFit, ATrajectoryShorterThanTheLogNamesItsFile) {
  TempDir dir;
  ASSERT_EQ(runCli("simulate --scene sample --scans 60 --out " + dir.path()).exit_code, 0);
  dir.write("short.tum", "0 0 0 0 0 0 0 1\n");
  const auto bad = runCli("eval revisit-fit " + dir.file("sample.log") + " " + dir.file("sample.tum") + " " +
                          dir.file("short.tum"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("short.tum:1: the trajectory has 1 poses but the log has more scans"),
            std::string::npos)
      << bad.err;
}

TEST(RevisitFit, PointToLineScoreOfAKnownOffset) {
  // scan i: a straight wall y = 1 sampled every 2 cm; scan j: the same wall seen from 5 cm lower
  std::vector<Eigen::Vector2f> wall_i, wall_j;
  for (int k = -50; k <= 50; ++k) {
    wall_i.emplace_back(0.02f * k, 1.0f);
    wall_j.emplace_back(0.02f * k + 0.01f, 1.05f);
  }
  std::vector<std::vector<Eigen::Vector2f>> scans(61, wall_i);
  scans[60] = wall_j;
  std::vector<Pose2D> exact(61), wrong(61);
  exact[60] = {0.0, -0.05, 0.0};  // scan 60's sensor 5 cm lower: its wall lands on scan 0's
  wrong[60] = {0.0, -0.02, 0.0};  // 3 cm off
  RevisitFitParams s;
  s.max_pairs = 1000;
  const RevisitFit fit = evaluateRevisitFit(scans, {exact, wrong}, s);
  ASSERT_EQ(fit.pairs, 1u);  // (0, 60) only: the other pairs are fewer than 60 scans apart
  EXPECT_NEAR(fit.residual[0], 0.0, 1e-5);
  EXPECT_NEAR(fit.residual[1], 0.03, 1e-4);  // point-to-line: the along-wall 1 cm offset does not count
  EXPECT_EQ(fit.best[0], 1u);
  EXPECT_THROW(evaluateRevisitFit(scans, {std::vector<Pose2D>(3)}), std::invalid_argument);
}

// ---- the Freiburg benchmark's relations metric ------------------------------------------------
namespace {
/// A square path of 40 poses 0.1 s apart; relations between pose i and i + 3 from the truth.
Trajectory squarePath() {
  Trajectory t;
  for (int i = 0; i < 40; ++i) t.push_back({100.0 + 0.1 * i, {0.2 * (i % 10), 0.3 * (i / 10), 0.05 * i}});
  return t;
}
std::vector<Relation> relationsOf(const Trajectory& truth, int step) {
  std::vector<Relation> r;
  for (std::size_t i = 0; i + step < truth.size(); ++i)
    r.push_back({truth[i].t, truth[i + step].t, between(truth[i].pose, truth[i + step].pose), i + 1});
  return r;
}
}  // namespace

TEST(RelationMetrics, TheTruthScoresZero) {
  const Trajectory truth = squarePath();
  const RelationMetrics m = evaluateRelations(truth, relationsOf(truth, 3));
  EXPECT_EQ(m.matched, 37u);
  EXPECT_EQ(m.unmatched, 0u);
  EXPECT_NEAR(m.translation.mean, 0.0, 1e-12);
  EXPECT_NEAR(m.rotation_deg.max, 0.0, 1e-9);
}

TEST(RelationMetrics, KnownTranslationAndRotationErrors) {
  // The estimate of every relation's end is off by 3 cm along the end's own x axis and 1 deg:
  // e = d*^-1 (+) d = (0.03, 0, 1 deg) for every relation whose end moved.
  const Trajectory truth = squarePath();
  Trajectory est = truth;
  const Pose2D off{0.03, 0.0, M_PI / 180.0};
  for (std::size_t i = 0; i < est.size(); ++i)
    if (i % 2 == 1) est[i].pose = compose(truth[i].pose, off);
  std::vector<Relation> rel;
  for (std::size_t i = 0; i + 1 < truth.size(); i += 2)  // (even, odd): only the end is perturbed
    rel.push_back({truth[i].t, truth[i + 1].t, between(truth[i].pose, truth[i + 1].pose), i + 1});
  const RelationMetrics m = evaluateRelations(est, rel);
  ASSERT_EQ(m.matched, 20u);
  EXPECT_NEAR(m.translation.mean, 0.03, 1e-9);
  EXPECT_NEAR(m.translation.std, 0.0, 1e-9);
  EXPECT_NEAR(m.rotation_deg.mean, 1.0, 1e-9);
  EXPECT_NEAR(m.translation_squared.mean, 0.0009, 1e-12);
  EXPECT_NEAR(m.rotation_squared_deg.mean, 1.0, 1e-9);
  // the error is measured in the frame of the true relation, independent of where the pair is
  const RelationMetrics shifted = evaluateRelations(
      [&] {
        Trajectory moved = est;
        for (auto& s : moved) s.pose = compose(Pose2D{5.0, -3.0, 1.0}, s.pose);
        return moved;
      }(),
      rel);
  EXPECT_NEAR(shifted.translation.mean, 0.03, 1e-9);
}

TEST(RelationMetrics, UnmatchedStampsAreCountedNotDropped) {
  const Trajectory truth = squarePath();
  std::vector<Relation> rel = relationsOf(truth, 3);
  rel[4].t2 += 5e-4;  // beyond the 1e-4 s tolerance
  rel[9].t1 += 5e-5;  // within it
  const RelationMetrics m = evaluateRelations(truth, rel);
  EXPECT_EQ(m.matched, 36u);
  EXPECT_EQ(m.unmatched, 1u);
  ASSERT_EQ(m.unmatched_lines.size(), 1u);
  EXPECT_EQ(m.unmatched_lines[0], 5u);
  for (auto& r : rel) r.t1 += 10.0;
  EXPECT_THROW(evaluateRelations(truth, rel), std::invalid_argument);
}

TEST(RelationMetrics, StampsOutOfOrderStillMatchTheirPose) {
  Trajectory truth = squarePath();
  const std::vector<Relation> rel = relationsOf(truth, 2);
  std::swap(truth[5], truth[6]);  // intel's stamps step back: poses carry their own stamp
  const RelationMetrics m = evaluateRelations(truth, rel);
  EXPECT_EQ(m.matched, rel.size());
  EXPECT_NEAR(m.translation.max, 0.0, 1e-12);
}

TEST(RelationMetrics, TheCliReadsTheBenchmarksRelationsAndNamesBadLines) {
  TempDir dir;
  const Trajectory truth = squarePath();
  writeTum(dir.file("t.tum"), truth);
  std::string text = "# t1 t2 x y z roll pitch yaw\n";
  char line[256];
  for (const Relation& r : relationsOf(truth, 3)) {
    std::snprintf(line, sizeof line, "%.6f %.6f %.6f %.6f 0 0 0 %.6f\n", r.t1, r.t2, r.motion.x, r.motion.y,
                  r.motion.theta);
    text += line;
  }
  dir.write("r.relations", text);
  const auto ok = runCli("eval relations " + dir.file("t.tum") + " " + dir.file("r.relations") + " --json -");
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  const auto j = nlohmann::json::parse(ok.out);
  EXPECT_EQ(j["matched"], 37);
  EXPECT_LT(j["translation_m"]["mean"].get<double>(), 1e-5);
  dir.write("bad.relations", text + "1 2 0 0 0.5 0 0 0\n");
  const auto bad = runCli("eval relations " + dir.file("t.tum") + " " + dir.file("bad.relations"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.relations:39"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("not planar"), std::string::npos) << bad.err;
  // the real file parses whole
  EXPECT_EQ(readRelations(sharedData("slam-benchmark/intel.relations")).size(), 2984u);
}

TEST(EvalCli, ByIndexMatchesPoseIWithPoseIWhenStampsAreUnusable) {
  // freiburg-campus' FLASER lines all carry the stamp 0: by time every pose matches the first
  TempDir dir;
  Trajectory truth, shifted;
  for (int i = 0; i < 50; ++i) {
    truth.push_back({0.0, {0.1 * i, 0.02 * i * i, 0.0}});
    shifted.push_back({0.0, {0.1 * i, 0.02 * i * i + (i % 2 ? 0.05 : -0.05), 0.0}});
  }
  writeTum(dir.file("truth.tum"), truth);
  writeTum(dir.file("est.tum"), shifted);
  const auto r = runCli("eval traj " + dir.file("est.tum") + " " + dir.file("truth.tum") +
                        " --by-index --no-align --json -");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["matched"], 50);
  EXPECT_NEAR(j["ate_rmse_m"].get<double>(), 0.05, 1e-6);
  shifted.pop_back();
  writeTum(dir.file("short.tum"), shifted);
  const auto bad = runCli("eval traj " + dir.file("short.tum") + " " + dir.file("truth.tum") + " --by-index");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("49 against 50"), std::string::npos) << bad.err;
}

// Issue #21, case 10: unbounded values in the text inputs.
TEST(ProbeFindings, AHugeTumPoseOrLabelIndexIsAnInputErrorNamingTheLine) {
  TempDir dir;
  const std::string tum = dir.write("t.tum", "0 0 0 0 0 0 0 1\n1 1e308 0 0 0 0 0 1\n");
  try {
    readTum(tum);
    ADD_FAILURE() << "1e308 accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2u);
    EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
  }
  EXPECT_EQ(runCli("eval traj " + tum + " " + tum).exit_code, 2);
  const std::string labels = dir.write("l.csv", "scan,beam,label\n4294967296,0,static\n");
  const auto r = runCli("eval labels " + labels + " " + labels);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("l.csv:2: scan index 4294967296 is out of range"), std::string::npos) << r.err;
  const std::string fine = dir.write("m.csv", "scan,beam,label\n4294967295,0,static\n");
  EXPECT_EQ(runCli("eval labels " + fine + " " + fine).exit_code, 0);
}

TEST(Trajectory, TumOrderSortsRealStampsAndScanPosesFindThemAgain) {
  // scan order with a step back (intel) and a tie
  const Trajectory scans = {
      {10.0, {0, 0, 0}}, {10.5, {1, 0, 0}}, {10.2, {2, 0, 0}}, {10.5, {3, 0, 0}}, {11.0, {4, 0, 0}}};
  TumStamping how;
  const Trajectory tum = tumOrder(scans, kDefaultScanRate, &how);
  ASSERT_EQ(tum.size(), scans.size());
  for (std::size_t i = 1; i < tum.size(); ++i) EXPECT_GT(tum[i].t, tum[i - 1].t);
  EXPECT_EQ(how.reordered, 1u);
  EXPECT_EQ(how.ties, 1u);
  EXPECT_FALSE(how.invented);
  EXPECT_EQ(tum[1].pose.x, 2.0);  // 10.2 before 10.5
  EXPECT_NEAR(tum[3].t, 10.5 + kTieStep, 1e-12);
  // each scan finds its own pose again, in scan order
  ScanPoses poses(tum);
  for (std::size_t i = 0; i < scans.size(); ++i) {
    const Pose2D* p = poses.find(i, scans[i].t);
    ASSERT_NE(p, nullptr) << i;
    EXPECT_EQ(p->x, scans[i].pose.x) << i;
  }
  // unusable stamps (all equal): i / rate, found by index
  const Trajectory zero = {{0, {0, 0, 0}}, {0, {1, 0, 0}}, {0, {2, 0, 0}}};
  const Trajectory invented = tumOrder(zero, 2.0, &how);
  EXPECT_TRUE(how.invented);
  EXPECT_EQ(invented[2].t, 1.0);
  ScanPoses by_index(invented);
  for (std::size_t i = 0; i < zero.size(); ++i) EXPECT_EQ(by_index.find(i, 0.0)->x, static_cast<double>(i));
  EXPECT_EQ(by_index.find(3, 0.0), nullptr);
}
