// `landscape simulate`: a named (or custom) scene written as a CMU log plus its ground truth.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "commands.h"
#include "core/atomic_output.h"
#include "landscape/core/labels.h"
#include "landscape/core/trajectory.h"
#include "landscape/io/cmu_writer.h"
#include "landscape/sim/simulation.h"
#include "landscape/sim/simulation3d.h"
#include "landscape/viz/image.h"

namespace landscape::cli {
namespace {

struct SimulateOptions {
  std::string scene = "sample";
  std::string out;
  bool png = false;
  // overrides of the named scene (unset: the scene's own value)
  std::optional<std::size_t> scans;
  std::optional<std::uint64_t> seed;
  std::optional<int> people, escorts;
  std::optional<double> speed_min, speed_max, crossing, stop_and_go, robot_speed, range_noise;
  std::optional<std::string> odometry_noise, world, wean_map;
};

sim::SceneParams configFrom(const SimulateOptions& o) {
  sim::SceneParams c = sim::namedScene(o.scene);
  if (o.scans) c.scans = *o.scans;
  if (o.seed) c.seed = *o.seed;
  if (o.people) c.people = *o.people;
  if (o.escorts) c.escorts = *o.escorts;
  if (o.speed_min) c.person_speed_min = *o.speed_min;
  if (o.speed_max) c.person_speed_max = *o.speed_max;
  if (o.crossing) c.crossing_fraction = *o.crossing;
  if (o.stop_and_go) c.stop_and_go_fraction = *o.stop_and_go;
  if (o.robot_speed) c.robot_speed = *o.robot_speed;
  if (o.range_noise) c.range_noise = *o.range_noise;
  if (o.odometry_noise) c.odometry_noise = *o.odometry_noise;
  if (o.world) c.world = sim::parseWorld(*o.world);
  if (o.wean_map) c.wean_map = *o.wean_map;
  return c;
}

struct Counts {
  std::size_t scans = 0, beams = 0, valid = 0, dynamic = 0, on_people = 0;
  double max_scan_dynamic_fraction = 0.0, max_scan_people_fraction = 0.0;
  double path_length = 0.0;
  Pose2D last_truth, last_odometry;
};

void count(Counts& k, const sim::SimScan& s, const Trajectory& truth) {
  std::size_t valid = 0, dynamic = 0, on_people = 0;
  for (std::size_t i = 0; i < s.labels.size(); ++i) {
    if (s.labels[i] == Label::Invalid) continue;
    ++valid;
    dynamic += s.labels[i] == Label::Dynamic;
    on_people += s.hit_person[i] >= 0;
  }
  k.scans++;
  k.beams += s.labels.size();
  k.valid += valid;
  k.dynamic += dynamic;
  k.on_people += on_people;
  if (valid > 0) {
    k.max_scan_dynamic_fraction = std::max(k.max_scan_dynamic_fraction, double(dynamic) / valid);
    k.max_scan_people_fraction = std::max(k.max_scan_people_fraction, double(on_people) / valid);
  }
  if (truth.size() > 1) {
    const Pose2D& a = truth[truth.size() - 2].pose;
    k.path_length += std::hypot(s.truth.x - a.x, s.truth.y - a.y);
  }
  k.last_truth = s.truth;
  k.last_odometry = s.odometry;
}

nlohmann::json sceneJson(const sim::SceneParams& c, const Counts& k, double seconds) {
  const double drift = std::hypot(k.last_truth.x - k.last_odometry.x, k.last_truth.y - k.last_odometry.y);
  return {{"scene", c.name},
          {"world", sim::worldName(c.world)},
          {"seed", c.seed},
          {"parameters",
           {{"scans", c.scans},
            {"people", c.people},
            {"escorts", c.escorts},
            {"person_speed_min", c.person_speed_min},
            {"person_speed_max", c.person_speed_max},
            {"crossing_fraction", c.crossing_fraction},
            {"stop_and_go_fraction", c.stop_and_go_fraction},
            {"robot_speed", c.robot_speed},
            {"odometry_noise", c.odometry_noise},
            {"range_noise", c.range_noise},
            {"max_range", c.max_range},
            {"dropout", c.dropout},
            {"scan_rate", c.scan_rate},
            {"odometry_rate", c.odometry_rate},
            {"beams", 180},
            {"dynamic_speed", sim::kDynamicSpeed}}},
          {"counts",
           {{"scans", k.scans},
            {"beams", k.beams},
            {"valid_beams", k.valid},
            {"dynamic_beams", k.dynamic},
            {"dynamic_fraction", k.valid ? double(k.dynamic) / k.valid : 0.0},
            {"people_fraction", k.valid ? double(k.on_people) / k.valid : 0.0},
            {"max_scan_dynamic_fraction", k.max_scan_dynamic_fraction},
            {"max_scan_people_fraction", k.max_scan_people_fraction},
            {"path_length_m", k.path_length},
            {"final_odometry_error_m", drift},
            {"final_odometry_heading_error_deg",
             std::abs(normalizeAngle(k.last_truth.theta - k.last_odometry.theta)) * 180.0 / M_PI}}},
          {"seconds", seconds}};
}

void drawScene(const std::string& path, const sim::Simulator& simulator, const Trajectory& truth) {
  MapCanvas canvas(simulator.map(), 2);
  const Rgb colours[6] = {{220, 40, 40}, {240, 140, 0}, {160, 0, 200},
                          {0, 150, 150}, {200, 0, 110}, {120, 90, 0}};
  const auto& tracks = simulator.personTracks();
  for (std::size_t p = 0; p < tracks.size(); ++p) canvas.polyline(tracks[p], colours[p % 6], 1);
  std::vector<Eigen::Vector2d> robot;
  for (const auto& s : truth) robot.emplace_back(s.pose.x, s.pose.y);
  canvas.polyline(robot, {0, 80, 255}, 3);
  if (!truth.empty()) {
    canvas.dot(robot.front(), 6, {0, 170, 0});
    canvas.heading(robot.front(), truth.front().pose.theta, 1.0, {0, 170, 0});
  }
  canvas.image().writePng(path);
}

void runSimulate(const SimulateOptions& opt) {
  const auto started = std::chrono::steady_clock::now();
  const sim::SceneParams config = configFrom(opt);
  sim::Simulator simulator(config);
  StagedFolder out(opt.out);
  const std::string base = config.name;
  std::string log;
  std::vector<LabelRow> labels;
  Trajectory truth;
  Counts counts;
  Progress progress("simulate: scan", config.scans);
  simulator.run(
      [&](const sim::OdometryRecord& r) { appendCmuOdometry(log, r.odometry, r.t); },
      [&](const sim::SimScan& s) {
        appendCmuScan(log, s.odometry, compose(s.odometry, {sim::kLaserOffset, 0.0, 0.0}), s.ranges, s.t);
        for (std::size_t i = 0; i < s.labels.size(); ++i)
          labels.push_back(
              {static_cast<std::uint32_t>(s.index), static_cast<std::uint32_t>(i), s.labels[i], 0});
        truth.push_back({s.t, s.truth});
        count(counts, s, truth);
        progress.update(s.index + 1);
      });
  progress.finish();
  writeTextAtomic(out.stagedPath(base + ".log"), log);
  writeLabels(out.stagedPath(base + ".labels.csv"), labels);
  writeTum(out.stagedPath(base + ".tum"), truth);
  const std::string pgm = out.stagedPath(base + ".map.pgm");
  out.stagedPath(base + ".map.yaml");
  writeMapServer(simulator.map(), pgm.substr(0, pgm.size() - 4));  // writes .pgm and .yaml
  if (opt.png) drawScene(out.stagedPath(base + ".png"), simulator, truth);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const nlohmann::json summary = sceneJson(config, counts, seconds);
  writeTextAtomic(out.stagedPath(base + ".json"), summary.dump(2) + "\n");
  out.commit();
  const auto& k = summary["counts"];
  std::printf(
      "scene %s (%s world, seed %llu): %zu scans, %zu valid beams, dynamic %.2f %% (max %.1f %% in one "
      "scan)\n",
      config.name.c_str(), sim::worldName(config.world).c_str(), static_cast<unsigned long long>(config.seed),
      counts.scans, counts.valid, 100.0 * k["dynamic_fraction"].get<double>(),
      100.0 * counts.max_scan_dynamic_fraction);
  std::printf("robot path %.1f m, final odometry error %.2f m / %.1f deg, %.2f s\n", counts.path_length,
              k["final_odometry_error_m"].get<double>(), k["final_odometry_heading_error_deg"].get<double>(),
              seconds);
  std::printf("wrote %s/%s.{log,labels.csv,tum,map.pgm,map.yaml,json%s}\n", opt.out.c_str(), base.c_str(),
              opt.png ? ",png" : "");
}

}  // namespace

struct NoiseOptions {
  std::string input, out, level = "bad";
  std::uint64_t seed = 1;
};

void addNoiseCommand(CLI::App* simulate) {
  auto opt = std::make_shared<NoiseOptions>();
  CLI::App* cmd =
      simulate->add_subcommand("noise", "add odometry drift to the poses of a log (CMU, CARMEN, DP-SLAM)");
  cmd->add_option("input", opt->input, "laser log")->required();
  cmd->add_option("--out", opt->out, "the log with drifting odometry")->required();
  cmd->add_option("--odometry-noise", opt->level, "drift level")
      ->check(CLI::IsMember(sim::odometryNoiseLevels()))
      ->capture_default_str();
  cmd->add_option("--seed", opt->seed, "random seed")->capture_default_str();
  cmd->callback([opt] {
    sim::addOdometryNoise(opt->input, opt->out, sim::odometryNoiseLevel(opt->level), opt->seed);
    std::printf("wrote %s (%s drift, seed %llu)\n", opt->out.c_str(), opt->level.c_str(),
                static_cast<unsigned long long>(opt->seed));
  });
}

/// `landscape simulate lidar --scene street|hall --out DIR`: a 3D LiDAR sequence in the
/// DynamicMap layout (+ KITTI with --kitti) with per-point ground truth.
void addLidarCommand(CLI::App* parent) {
  struct LidarOptions {
    std::string scene = "street", out;
    bool kitti = false;
    std::optional<int> rings, columns, frames, people, cars;
    std::optional<std::uint64_t> seed;
    double drift_yaw = sim3d::SceneParams{}.drift_yaw, drift_scale = sim3d::SceneParams{}.drift_scale;
  };
  auto opt = std::make_shared<LidarOptions>();
  const sim3d::SceneParams defaults;
  CLI::App* cmd = parent->add_subcommand(
      "lidar", "a spinning 3D LiDAR among moving people and cars: DynamicMap layout + ground truth");
  cmd->add_option("--scene", opt->scene, "street or hall")
      ->check(CLI::IsMember(sim3d::sceneNames()))
      ->capture_default_str();
  cmd->add_option("--out", opt->out, "output folder: pcd/NNNNNN.pcd, gt_cloud.pcd, poses.txt, scene.json")
      ->required();
  cmd->add_flag("--kitti", opt->kitti,
                "also velodyne/NNNNNN.bin + labels/NNNNNN.label (SemanticKITTI classes)");
  cmd->add_option("--rings", opt->rings,
                  "beams in elevation (default " + std::to_string(defaults.lidar.rings) + ")")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--columns", opt->columns,
                  "azimuth steps per revolution (default " + std::to_string(defaults.lidar.columns) + ")")
      ->check(CLI::Range(8, 8192));
  cmd->add_option("--frames", opt->frames, "revolutions (default " + std::to_string(defaults.frames) + ")")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--people", opt->people, "walkers (scene's own by default)")->check(CLI::Range(0, 1000));
  cmd->add_option("--cars", opt->cars, "moving cars (scene's own by default)")->check(CLI::Range(0, 1000));
  cmd->add_option("--seed", opt->seed, "random seed (default " + std::to_string(defaults.seed) + ")");
  cmd->add_option("--drift-yaw", opt->drift_yaw,
                  "odometry in the frames turns this much more, rad per metre (poses.txt stays true)")
      ->capture_default_str();
  cmd->add_option("--drift-scale", opt->drift_scale,
                  "odometry in the frames overstates each step by this fraction")
      ->capture_default_str()
      ->check(CLI::Range(-0.5, 0.5));
  cmd->callback([opt] {
    const auto started = std::chrono::steady_clock::now();
    sim3d::SceneParams s = sim3d::namedScene(opt->scene);
    s.drift_yaw = opt->drift_yaw;
    s.drift_scale = opt->drift_scale;
    if (opt->rings) s.lidar.rings = *opt->rings;
    if (opt->columns) s.lidar.columns = *opt->columns;
    if (opt->frames) s.frames = *opt->frames;
    if (opt->people) s.people = *opt->people;
    if (opt->cars) s.cars = *opt->cars;
    if (opt->seed) s.seed = *opt->seed;
    const sim3d::SequenceCounts k = sim3d::writeSequence(s, opt->out, opt->kitti);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    const nlohmann::json j = {{"scene", s.scene},
                              {"frames", k.frames},
                              {"rings", s.lidar.rings},
                              {"columns", s.lidar.columns},
                              {"people", s.people},
                              {"cars", s.cars},
                              {"seed", s.seed},
                              {"drift_yaw", s.drift_yaw},
                              {"drift_scale", s.drift_scale},
                              {"points", k.points},
                              {"dynamic_points", k.dynamic_points},
                              {"gt_points", k.gt_points},
                              {"gt_dynamic_points", k.gt_dynamic_points},
                              {"seconds", seconds}};
    writeTextAtomic(opt->out + "/scene.json", j.dump(2) + "\n");
    std::printf(
        "lidar scene %s: %zu frames, %zu points (%.2f %% dynamic); gt_cloud.pcd %zu points (%zu dynamic) in "
        "%.1f s\n",
        s.scene.c_str(), k.frames, k.points, k.points ? 100.0 * k.dynamic_points / k.points : 0.0,
        k.gt_points, k.gt_dynamic_points, seconds);
  });
}

void addSimulateCommand(CLI::App& app) {
  auto opt = std::make_shared<SimulateOptions>();
  const sim::SceneParams defaults;
  CLI::App* cmd =
      app.add_subcommand("simulate", "simulate a scene: CMU log + ground-truth labels, trajectory and map");
  cmd->require_subcommand(0, 1);
  addNoiseCommand(cmd);
  addLidarCommand(cmd);
  cmd->add_option("--scene", opt->scene, "named scene")
      ->check(CLI::IsMember(sim::sceneNames()))
      ->capture_default_str();
  cmd->add_option("--out", opt->out, "output folder (created if missing); required for a scene");
  cmd->add_flag("--png", opt->png, "also draw the scene (map, robot path, people's tracks)");
  cmd->add_option("--scans", opt->scans, "number of scans (scene's own by default)");
  cmd->add_option("--seed", opt->seed, "random seed (default " + std::to_string(defaults.seed) + ")");
  cmd->add_option("--people", opt->people, "walkers with their own routes");
  cmd->add_option("--escorts", opt->escorts, "people walking along with the robot");
  cmd->add_option("--speed-min", opt->speed_min,
                  "slowest walker, m/s (default " + std::to_string(defaults.person_speed_min) + ")");
  cmd->add_option("--speed-max", opt->speed_max,
                  "fastest walker, m/s (default " + std::to_string(defaults.person_speed_max) + ")");
  cmd->add_option("--crossing", opt->crossing,
                  "share of walkers crossing in front of the robot (default " +
                      std::to_string(defaults.crossing_fraction) + ")");
  cmd->add_option("--stop-and-go", opt->stop_and_go, "share of walkers that stand still, then walk");
  cmd->add_option("--robot-speed", opt->robot_speed,
                  "m/s (default " + std::to_string(defaults.robot_speed) + ")");
  cmd->add_option("--range-noise", opt->range_noise,
                  "m, one sigma (default " + std::to_string(defaults.range_noise) + ")");
  cmd->add_option("--odometry-noise", opt->odometry_noise,
                  "drift level (default " + defaults.odometry_noise + ")")
      ->check(CLI::IsMember(sim::odometryNoiseLevels()));
  cmd->add_option("--world", opt->world, "override the scene's world: office, hall, loop, wean")
      ->check(CLI::IsMember({"office", "hall", "loop", "wean"}));
  cmd->add_option("--wean-map", opt->wean_map, "wean.dat(.gz) for the wean world");
  cmd->callback([opt, cmd] {
    if (!cmd->get_subcommands().empty()) return;  // `simulate noise` or `simulate lidar` ran instead
    if (opt->out.empty()) throw CLI::RequiredError("--out");
    runSimulate(*opt);
  });
}

}  // namespace landscape::cli
