// `landscape slam LOG --out DIR`: classify every scan, then SLAM on the static points.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "landscape/atomic_output.h"
#include "landscape/error.h"
#include "landscape/frame_reader.h"
#include "landscape/image.h"
#include "landscape/log_reader.h"
#include "landscape/sequence_classifier.h"
#include "landscape/slam2d.h"
#include "landscape/slam3d.h"
#include "landscape/trajectory.h"
#include "map_outputs.h"

namespace landscape::cli {
namespace {

struct SlamOptions {
  std::string input, out;
  Format format = Format::Auto;
  BagTopics topics;
  PointsFrame points_frame = PointsFrame::Auto;
  std::size_t window = kDefaultWindow;
  SequenceOptions sequence;
  bool no_filter = false, odometry_only = false;
  double scan_rate = kDefaultScanRate;
  std::string trajectory_format = "tum";
  SlamParams slam;
  ClassifierParams classifier;
  Slam3DParams slam3d;
  MapOutputOptions map;
};

/// A 3D sequence (DynamicMap, KITTI or cloud folder; the frames' poses = the odometry): each frame classified
/// against the frames around it (the window aligned by ICP: odometry poses drift), its static points
/// registered onto the submap of the last keyframes (Slam3D), and inserted at that pose into the
/// OctoMap. trajectory.tum and the map products are in the sequence's own frame, like gt_cloud.pcd.
void runSequenceSlam(SlamOptions& opt, Format format);

/// One warning when trajectory.tum's stamps are not the log's scan stamps in log order.
void warnAboutStamps(const std::string& input, const TumStamping& s, double rate) {
  if (s.invented)
    std::fprintf(
        stderr,
        "landscape: warning: %s: the scans carry no usable timestamps (none, or fewer than half distinct); "
        "trajectory.tum is stamped at %g scans/s (--scan-rate)\n",
        input.c_str(), rate);
  else if (s.reordered > 0 || s.ties > 0)
    std::fprintf(
        stderr,
        "landscape: warning: %s: %zu scans are earlier than the scan before them and %zu share a stamp; "
        "trajectory.tum lists the poses by time (ties %g s apart)\n",
        input.c_str(), s.reordered, s.ties, kTieStep);
}

void runSequenceSlam(SlamOptions& opt, Format format) {
  const auto started = std::chrono::steady_clock::now();
  FrameReader reader(opt.input, format, {}, opt.points_frame);
  StagedFolder out(opt.out);
  SequenceClassifierParams sequence = opt.sequence.params(firstFrame(opt.input, format, opt.points_frame));
  sequence.classifier.align_window = true;  // VIEWPOINT is odometry here
  FrameStreamClassifier classifier(sequence);
  Slam3D slam(opt.slam3d);
  resolveMaxRange(opt.map, nullptr);
  OccupancyMapBuilder builder(opt.map.map);
  const double thin = std::min(0.01, opt.map.map.resolution / 5.0);
  VoxelPoints kept(thin), removed(thin);
  Trajectory3 trajectory;
  double classify_ms = 0.0, insert_ms = 0.0;
  std::size_t frames = 0, points = 0, dynamic = 0;
  Progress progress("slam: frame", reader.knownFrameCount());
  auto process = [&](const Frame& frame, const std::vector<Label>* labels) {
    const Cloud& cloud = frame.cloud;
    Eigen::Isometry3d odometry = Eigen::Isometry3d::Identity();
    odometry.translation() = cloud.sensor_origin_.head<3>().cast<double>();
    odometry.linear() = cloud.sensor_orientation_.cast<double>().normalized().toRotationMatrix();
    std::vector<Eigen::Vector3f> statics, movers;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Eigen::Vector3f p(cloud[i].x, cloud[i].y, cloud[i].z);
      if (!p.allFinite()) continue;
      ((labels && (*labels)[i] == Label::Dynamic) ? movers : statics).push_back(p);
    }
    const Eigen::Isometry3d pose = opt.odometry_only ? odometry : slam.add(statics, odometry);
    trajectory.push_back({frame.timestamp, pose});
    const auto t0 = std::chrono::steady_clock::now();
    const Eigen::Isometry3f T = pose.cast<float>();
    for (auto& p : statics) kept.add(p = T * p);
    for (const auto& p : movers) removed.add(T * p);
    builder.insert(statics, {}, pose.translation().cast<float>());
    insert_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    points += cloud.size();
    dynamic += movers.size();
    progress.update(++frames);
  };
  Frame frame;
  if (opt.no_filter) {
    while (reader.next(frame)) process(frame, nullptr);
  } else {
    classifyFrames(reader, classifier, [&](const ClassifiedFrame& c) {
      classify_ms += c.milliseconds;
      process(c.frame, &c.labels);
    });
  }
  progress.finish();
  checkInterrupted();
  // the trajectory in the sequence's frame, like map.bt and the clouds; stamped by the frames'
  // own times where they carry them
  if (!reader.hasStamps()) {
    for (std::size_t i = 0; i < trajectory.size(); ++i)
      trajectory[i].t = static_cast<double>(i) / opt.scan_rate;
    std::fprintf(
        stderr,
        "landscape: warning: %s: the frames carry no time stamps; trajectory.tum is stamped at %g frames/s "
        "(--scan-rate)\n",
        opt.input.c_str(), opt.scan_rate);
  }
  writeTum(out.stagedPath("trajectory.tum"), trajectory);
  if (opt.trajectory_format == "kitti") writeKittiPoses(out.stagedPath("trajectory.txt"), trajectory);
  octomap::OcTree& tree = builder.tree();
  writeOctree(tree, out.stagedPath("map.bt"));
  if (opt.map.ot) writeOctree(tree, out.stagedPath("map.ot"));
  writeMapPoints(out.stagedPath("static_points.pcd"), out.finalPath("static_points.pcd"), kept);
  writeMapPoints(out.stagedPath("removed_points.pcd"), out.finalPath("removed_points.pcd"), removed);
  if (opt.map.png) {
    std::vector<Eigen::Vector3f> path;
    for (const auto& s : trajectory) path.push_back(s.pose.translation().cast<float>());
    topDownImage(kept.points(), opt.map.png_dynamic ? removed.points() : std::vector<Eigen::Vector3f>{}, path,
                 opt.map.map.resolution)
        .writePng(out.stagedPath("map.png"));
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  nlohmann::json summary = {{"input", opt.input},
                            {"frames", frames},
                            {"points", points},
                            {"dynamic_points", dynamic},
                            {"filter", !opt.no_filter},
                            {"odometry_only", opt.odometry_only},
                            {"keyframes", slam.keyframes()},
                            {"registrations_rejected", slam.rejected()},
                            {"time_ms",
                             {{"classify", classify_ms},
                              {"register", slam.registrationMilliseconds()},
                              {"insert", insert_ms},
                              {"total", seconds * 1000.0}}},
                            {"map",
                             {{"resolution_m", tree.getResolution()},
                              {"leaves", tree.getNumLeafNodes()},
                              {"static_points", kept.size()}}}};
  if (!opt.no_filter) summary["lidar"] = opt.sequence.beamsJson(sequence);
  writeTextAtomic(out.stagedPath("summary.json"), summary.dump(2) + "\n");
  out.commit();
  const double per = frames ? 1.0 / static_cast<double>(frames) : 0.0;
  std::printf(
      "slam (3D): %zu frames, %zu keyframes, %zu registrations rejected; %.2f %% of the points dynamic\n",
      frames, slam.keyframes(), slam.rejected(),
      points ? 100.0 * static_cast<double>(dynamic) / static_cast<double>(points) : 0.0);
  std::printf("  per frame: classify %.1f ms, register %.1f ms, insert %.1f ms; %.2f s in all\n",
              classify_ms * per, slam.registrationMilliseconds() * per, insert_ms * per, seconds);
  std::printf("wrote %s/{trajectory.tum,summary.json,map.bt,%s%sstatic_points.pcd,removed_points.pcd}\n",
              opt.out.c_str(), opt.map.ot ? "map.ot," : "", opt.map.png ? "map.png," : "");
}

/// Each closure that passed registration: its two scans, how far it moved the later keyframe (m,
/// rad), and whether the optimised graph kept it.
nlohmann::json closuresJson(const std::vector<LoopClosureRecord>& closures) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& c : closures)
    out.push_back({{"from_scan", c.from_scan},
                   {"to_scan", c.to_scan},
                   {"shift_m", c.shift},
                   {"turn_rad", c.turn},
                   {"kept", c.kept}});
  return out;
}

void runSlam(SlamOptions& opt) {
  const Format format = opt.format == Format::Auto ? detectFormat(opt.input) : opt.format;
  resolveResolution(opt.map, isSequence(format));
  if (!isSequence(format) && opt.points_frame != PointsFrame::Auto)
    throw CLI::ValidationError("--points-frame is for 3D sequences");
  if (isSequence(format)) return runSequenceSlam(opt, format);
  const auto started = std::chrono::steady_clock::now();
  opt.slam.filter = !opt.no_filter;
  // the map is built in a second pass over the log once the trajectory is final, so that no
  // scan is kept in memory: the log must be a file that can be read twice
  if (!std::filesystem::is_regular_file(opt.input) && std::filesystem::exists(opt.input))
    throw InputError(opt.input, 0,
                     "slam reads the log twice (trajectory, then map): give a file, not a pipe");
  auto reader = openLog(opt.input, opt.format, opt.topics);
  StagedFolder out(opt.out);
  std::ofstream labels(out.stagedPath("labels.csv"), std::ios::binary);
  if (!labels) throw OutputError(out.finalPath("labels.csv"), "cannot create");
  labels << "scan,beam,label\n";
  ScanStreamClassifier classifier(opt.classifier, opt.window);
  Slam2D slam(opt.slam);
  Trajectory odometry;
  double classify_ms = 0, first_t = 0, last_t = 0;
  std::size_t scans = 0, abstained = 0, valid_beams = 0, dynamic_beams = 0;
  Progress progress("slam: scan");
  RangeSurvey ranges;  // for --max-range auto
  auto on_scan = [&](const ClassifiedScan& c) {
    ranges.add(c.scan);
    for (std::size_t b = 0; b < c.beam_labels.size(); ++b)
      labels << c.scan.index << ',' << b << ',' << labelName(c.beam_labels[b]) << '\n';
    classify_ms += c.milliseconds;
    abstained += c.window.abstained ? 1 : 0;
    for (Label l : c.beam_labels) {
      valid_beams += l != Label::Invalid;
      dynamic_beams += l == Label::Dynamic;
    }
    odometry.push_back({c.scan.timestamp, c.scan.odometry});
    if (!opt.odometry_only) slam.add(c);
    if (scans == 0) first_t = c.scan.timestamp;
    last_t = c.scan.timestamp;
    progress.update(++scans);
  };
  if (opt.no_filter) {
    // every return static: no classification to run
    Scan scan;
    ClassifiedScan c;
    while (reader->next(scan)) {
      c.scan = scan;
      c.beam_labels.assign(scan.size(), Label::Invalid);
      for (std::size_t b = 0; b < scan.size(); ++b)
        if (scan.hasReturn(b)) c.beam_labels[b] = Label::Static;
      on_scan(c);
    }
  } else {
    classifyStream(*reader, classifier, on_scan);
  }
  progress.finish();
  labels.flush();
  if (!labels) throw OutputError(out.finalPath("labels.csv"), "write failed (disk full?)");
  labels.close();
  checkInterrupted();
  const Trajectory trajectory = opt.odometry_only ? relativeToFirst(odometry) : slam.finish();
  TumStamping stamping;
  const Trajectory tum = tumOrder(trajectory, opt.scan_rate, &stamping, reader->stats().has_timestamps);
  writeTum(out.stagedPath("trajectory.tum"), tum);
  if (opt.trajectory_format == "kitti") writeKittiPoses(out.stagedPath("trajectory.txt"), toTrajectory3(tum));
  warnAboutStamps(opt.input, stamping, opt.scan_rate);
  // the occupancy map: every scan's static points at its optimised pose (second pass)
  const auto map_start = std::chrono::steady_clock::now();
  resolveMaxRange(opt.map, &ranges);
  OccupancyMapBuilder builder(opt.map.map);
  MapProducts products(opt.map.map.resolution);
  auto second_pass = openLog(opt.input, opt.format, opt.topics);
  second_pass->setWarningHandler([](const std::string&) {});  // said once already, by the first pass
  std::unique_ptr<LabelsReader> beam_labels;
  if (!opt.no_filter) beam_labels = std::make_unique<LabelsReader>(out.stagedPath("labels.csv"));
  insertLog(*second_pass, trajectory, out.finalPath("trajectory.tum"), beam_labels.get(), builder, products,
            "slam: map, scan");
  nlohmann::json map_summary = writeMapOutputs(out, builder, trajectory, products, opt.map);
  const double map_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - map_start).count();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const SlamSummary& s = slam.summary();
  const double duration = last_t - first_t;
  const nlohmann::json summary = {
      {"input", opt.input},
      {"scans", scans},
      {"filter", !opt.no_filter},
      {"odometry_only", opt.odometry_only},
      {"classifier",
       {{"valid_beams", valid_beams},
        {"dynamic_beams", dynamic_beams},
        {"dynamic_fraction",
         valid_beams ? static_cast<double>(dynamic_beams) / static_cast<double>(valid_beams) : 0.0},
        {"abstained_windows", abstained},
        {"window_reach_m", opt.classifier.window_reach},
        {"min_window", opt.classifier.min_window}}},
      {"keyframes", s.keyframes},
      {"matches_rejected", s.matches_rejected},
      {"motion_check", {{"failed", s.motion_checks_failed}, {"overruled", s.motion_checks_overruled}}},
      {"loop_closures",
       {{"accepted", s.loops_accepted},
        {"rejected", s.loops_rejected},
        {"inconsistent", s.loops_inconsistent},
        {"optimisations", s.optimisations},
        {"closures", closuresJson(s.closures)}}},
      {"time_ms",
       {{"classify", classify_ms},
        {"match", s.match_ms},
        {"loops", s.loop_ms},
        {"optimise", s.optimise_ms},
        {"map", map_ms},
        {"total", seconds * 1000.0}}},
      {"map", map_summary},
      {"tum_stamps",
       {{"reordered", stamping.reordered}, {"ties", stamping.ties}, {"invented", stamping.invented}}},
      {"log_duration_s", duration},
      {"real_time_factor", seconds > 0 ? duration / seconds : 0.0}};
  writeTextAtomic(out.stagedPath("summary.json"), summary.dump(2) + "\n");
  out.commit();
  std::printf(
      "slam: %zu scans, %zu keyframes, %zu loop closures (%zu rejected by registration, %zu inconsistent), "
      "%zu scan matches rejected\n",
      scans, s.keyframes, s.loops_accepted, s.loops_rejected, s.loops_inconsistent, s.matches_rejected);
  if (!opt.no_filter)
    std::printf(
        "filter: %.2f %% of %zu returns dynamic; abstained in %zu of %zu windows (fewer than %zu scans "
        "within %.2f m)\n",
        valid_beams ? 100.0 * static_cast<double>(dynamic_beams) / static_cast<double>(valid_beams) : 0.0,
        valid_beams, abstained, scans, opt.classifier.min_window, opt.classifier.window_reach);
  std::printf(
      "%.2f s for %.1f s of data (%.0fx real time); wrote "
      "%s/{trajectory.tum,labels.csv,summary.json,map.bt,map.pgm,map.yaml,map.png,static_points.pcd}\n",
      seconds, duration, seconds > 0 ? duration / seconds : 0.0, opt.out.c_str());
}

}  // namespace

void addSlamCommand(CLI::App& app) {
  auto opt = std::make_shared<SlamOptions>();
  CLI::App* cmd = app.add_subcommand("slam", "SLAM on the static points: trajectory, labels, summary");
  cmd->add_option("input", opt->input,
                  "laser log (CMU, CARMEN, DP-SLAM, ROS 1 bag), or a 3D sequence folder: DynamicMap "
                  "(pcd/NNNNNN.pcd, world-frame points, the odometry in VIEWPOINT), KITTI (velodyne/*.bin + "
                  "poses.txt) or clouds "
                  "(*.pcd, *.ply) + trajectory.tum")
      ->required();
  cmd->add_option("--out", opt->out, "output folder")->required();
  addLogOptions(*cmd, opt->format, opt->topics);
  addPointsFrameOption(*cmd, opt->points_frame);
  cmd->add_option("--trajectory-format", opt->trajectory_format,
                  "tum: trajectory.tum; kitti: also trajectory.txt, the KITTI poses layout (3x4 [R | t] a "
                  "line, no stamps)")
      ->check(CLI::IsMember({"tum", "kitti"}))
      ->capture_default_str();
  cmd->add_option(
         "--scan-rate", opt->scan_rate,
         "scans (frames) per second, to stamp trajectory.tum when the log's scans carry no usable stamps")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--window", opt->window, "classification window, scans")->capture_default_str();
  addSequenceOptions(*cmd, opt->sequence);
  cmd->add_flag(
      "--no-filter", opt->no_filter,
      "every point static: the same pipeline without the classifier (not run; labels.csv says static)");
  addWindowEvidenceOptions(*cmd, opt->classifier);
  cmd->add_flag("--odometry-only", opt->odometry_only, "write the raw odometry trajectory");
  cmd->add_option("--keyframe-distance", opt->slam.keyframe_distance, "m between keyframes")
      ->capture_default_str();
  RegistrationSettings& r3 = opt->slam3d.registration;
  cmd->add_option(
         "--method",
         [&r3](const CLI::results_t& v) {
           r3.method = parseRegistrationMethod(v[0]);
           return true;
         },
         "3D sequences: registration onto the submap by icp, plane (point-to-plane), gicp or ndt")
      ->check(CLI::IsMember({"icp", "plane", "gicp", "ndt"}))
      ->default_str(registrationMethodName(r3.method));
  cmd->add_option("--voxel", r3.voxel, "3D sequences: the registration's voxel downsampling, m")
      ->capture_default_str();
  cmd->add_option("--max-distance", r3.max_distance,
                  "3D sequences: the registration's correspondence rejection distance, m")
      ->capture_default_str();
  cmd->add_option("--min-range", opt->slam3d.min_range,
                  "3D sequences: points closer than this to the sensor are not registered, m")
      ->capture_default_str();
  cmd->add_option("--loop-radius", opt->slam.loop_search_radius,
                  "m: loop candidates within this (+ loop drift of the path between)")
      ->capture_default_str();
  cmd->add_option("--loop-max-fitness", opt->slam.loop_max_fitness,
                  "m^2: a closure's mean squared point-to-line residual may reach this, or "
                  "--loop-fitness-factor x the scan matches' median")
      ->capture_default_str();
  cmd->add_option("--loop-fitness-factor", opt->slam.loop_fitness_factor, "see --loop-max-fitness")
      ->capture_default_str();
  cmd->add_option("--loop-drift", opt->slam.loop_drift, "share of the path a loop may have drifted")
      ->capture_default_str();
  cmd->add_option("--loop-optimise-chi2", opt->slam.loop_optimise_chi2,
                  "closures the graph already agrees with (chi2 at most this) are added without optimising")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--odometry-sigma-translation", opt->slam.odometry_translation,
                  "odometry noise: sigma of translation, m per sqrt(m)")
      ->capture_default_str();
  cmd->add_option("--odometry-sigma-rotation", opt->slam.odometry_rotation,
                  "odometry noise: sigma of rotation, rad per sqrt(m + rad)")
      ->capture_default_str();
  cmd->add_option("--odometry-constraint", opt->slam.odometry_constraint,
                  "odometry between keyframes as a pose-graph constraint (true/false)")
      ->capture_default_str();
  cmd->add_option("--correlative-front-end", opt->slam.correlative_front_end,
                  "seed each scan match with a correlative search around the odometry (true/false)")
      ->capture_default_str();
  cmd->add_option("--motion-check-sigmas", opt->slam.motion_check_sigmas,
                  "a scan match may disagree with odometry by this many sigmas of the odometry noise ...")
      ->capture_default_str();
  cmd->add_option("--motion-check-translation", opt->slam.motion_check_translation,
                  "... and at least by this (m) ...")
      ->capture_default_str();
  cmd->add_option("--motion-check-rotation", opt->slam.motion_check_rotation, "... and this (rad)")
      ->capture_default_str();
  cmd->add_option(
         "--motion-check-margin", opt->slam.motion_check_margin,
         "... unless the match explains this much larger a share of the scan than the odometry (< 0: never)")
      ->capture_default_str();
  cmd->add_option("--motion-check-span", opt->slam.motion_check_span,
                  "the motion check compares with the odometry over this many scans back (1: one step) ...")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--motion-check-span-path", opt->slam.motion_check_span_path,
                  "... and at most this path (m)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  addMapOptions(*cmd, opt->map);
  cmd->callback([opt] { runSlam(*opt); });
}

}  // namespace landscape::cli
