// `landscape slam LOG --out DIR`: classify every scan, then SLAM on the static points
// (LogSlamPipeline, SequenceSlamPipeline).
#include <cstdio>

#include "commands.h"
#include "landscape/pipeline/log_slam.h"
#include "landscape/pipeline/sequence_slam.h"
#include "map_options.h"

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

void runSequenceSlam(const SlamOptions& opt, Format format) {
  SequenceSlamParams p;
  p.format = format;
  p.topics = opt.topics;
  p.points_frame = opt.points_frame;
  p.filter = !opt.no_filter;
  p.odometry_only = opt.odometry_only;
  p.scan_rate = opt.scan_rate;
  p.trajectory_format = parseTrajectoryFormat(opt.trajectory_format);
  p.sequence = opt.sequence.resolved();
  p.slam = opt.slam3d;
  p.map = opt.map.resolved();
  const SequenceSlamResult r = SequenceSlamPipeline(p).run(opt.input, opt.out);
  const double per = r.frames ? 1.0 / static_cast<double>(r.frames) : 0.0;
  std::printf(
      "slam (3D): %zu frames, %zu keyframes, %zu registrations rejected; %.2f %% of the points dynamic\n",
      r.frames, r.keyframes, r.registrations_rejected,
      r.points ? 100.0 * static_cast<double>(r.dynamic_points) / static_cast<double>(r.points) : 0.0);
  std::printf("  per frame: classify %.1f ms, register %.1f ms, insert %.1f ms; %.2f s in all\n",
              r.classify_ms * per, r.register_ms * per, r.insert_ms * per, r.total_ms / 1000.0);
  std::printf("wrote %s/{trajectory.tum,summary.json,map.bt,%s%sstatic_points.pcd,removed_points.pcd}\n",
              opt.out.c_str(), p.map.ot ? "map.ot," : "", p.map.png ? "map.png," : "");
}

void runSlam(const SlamOptions& opt) {
  const Format format = opt.format == Format::Auto ? detectFormat(opt.input) : opt.format;
  const bool sequence = isSequenceInput(opt.input, format, opt.topics);
  if (!sequence && opt.points_frame != PointsFrame::Auto)
    throw CLI::ValidationError("--points-frame is for 3D sequences");
  if (sequence) return runSequenceSlam(opt, format);
  LogSlamParams p;
  p.format = opt.format;
  p.topics = opt.topics;
  p.window = opt.window;
  p.filter = !opt.no_filter;
  p.odometry_only = opt.odometry_only;
  p.scan_rate = opt.scan_rate;
  p.trajectory_format = parseTrajectoryFormat(opt.trajectory_format);
  p.classifier = opt.classifier;
  p.slam = opt.slam;
  p.map = opt.map.resolved();
  const LogSlamResult r = LogSlamPipeline(p).run(opt.input, opt.out);
  const SlamSummary& s = r.slam;
  const double seconds = r.total_ms / 1000.0;
  std::printf(
      "slam: %zu scans, %zu keyframes, %zu loop closures (%zu rejected by registration, %zu inconsistent), "
      "%zu scan matches rejected\n",
      r.scans, s.keyframes, s.loops_accepted, s.loops_rejected, s.loops_inconsistent, s.matches_rejected);
  if (p.filter)
    std::printf(
        "filter: %.2f %% of %zu returns dynamic; abstained in %zu of %zu windows (fewer than %zu scans "
        "within %.2f m)\n",
        r.valid_beams ? 100.0 * static_cast<double>(r.dynamic_beams) / static_cast<double>(r.valid_beams)
                      : 0.0,
        r.valid_beams, r.abstained_windows, r.scans, p.classifier.min_window, p.classifier.window_reach);
  std::printf(
      "%.2f s for %.1f s of data (%.0fx real time); wrote "
      "%s/{trajectory.tum,labels.csv,summary.json,map.bt,map.pgm,map.yaml,map.png,static_points.pcd}\n",
      seconds, r.log_duration, seconds > 0 ? r.log_duration / seconds : 0.0, opt.out.c_str());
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
      ->check(CLI::IsMember(trajectoryFormatNames()))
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
  cmd->add_option("--keyframe-distance", opt->slam.front_end.keyframe_distance, "m between keyframes")
      ->capture_default_str();
  RegistrationParams& r3 = opt->slam3d.registration;
  cmd->add_option(
         "--method",
         [&r3](const CLI::results_t& v) {
           r3.method = parseRegistrationMethod(v[0]);
           return true;
         },
         "3D sequences: registration onto the submap by icp, plane (point-to-plane), gicp or ndt")
      ->check(CLI::IsMember(registrationMethodNames()))
      ->default_str(registrationMethodName(r3.method));
  cmd->add_option("--voxel", r3.voxel, "3D sequences: the registration's voxel downsampling, m")
      ->capture_default_str();
  cmd->add_option("--max-distance", r3.max_distance,
                  "3D sequences: the registration's correspondence rejection distance, m")
      ->capture_default_str();
  cmd->add_option("--min-range", opt->slam3d.min_range,
                  "3D sequences: points closer than this to the sensor are not registered, m")
      ->capture_default_str();
  cmd->add_option("--loop-radius", opt->slam.loop.search_radius,
                  "m: loop candidates within this (+ loop drift of the path between)")
      ->capture_default_str();
  cmd->add_option("--loop-max-fitness", opt->slam.loop.max_fitness,
                  "m^2: a closure's mean squared point-to-line residual may reach this, or "
                  "--loop-fitness-factor x the scan matches' median")
      ->capture_default_str();
  cmd->add_option("--loop-fitness-factor", opt->slam.loop.fitness_factor, "see --loop-max-fitness")
      ->capture_default_str();
  cmd->add_option("--loop-max-window", opt->slam.loop.max_window,
                  "m: the loop search window (+- loop drift of the path between) is at most this, plus "
                  "loop drift of the path since the last closure ...")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--loop-max-open-window", opt->slam.loop.max_open_window,
                  "... and never more than this (m)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--loop-drift", opt->slam.loop.drift, "share of the path a loop may have drifted")
      ->capture_default_str();
  cmd->add_option(
         "--loop-optimise-chi2", opt->slam.loop.optimise_chi2,
         "closures are added without optimising the graph until their summed chi2 passes this (0: each "
         "optimised at once)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--loop-max-residual", opt->slam.loop.max_residual,
                  "m: a closure the optimised graph leaves farther off than this is dropped")
      ->capture_default_str();
  cmd->add_option("--point-sigma", opt->slam.front_end.point_sigma,
                  "m: a scan point's residual sigma when a scan match is weighed against the odometry's "
                  "prediction (0: no prior)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option(
         "--refine-keyframes", opt->slam.back_end.refine_keyframes,
         "each scan registered again onto the optimised keyframes within this many of its own (0: off)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--odometry-sigma-translation", opt->slam.back_end.odometry_translation,
                  "odometry noise: sigma of translation, m per sqrt(m)")
      ->capture_default_str();
  cmd->add_option("--odometry-sigma-rotation", opt->slam.back_end.odometry_rotation,
                  "odometry noise: sigma of rotation, rad per sqrt(m + rad)")
      ->capture_default_str();
  cmd->add_option("--odometry-constraint", opt->slam.back_end.odometry_constraint,
                  "odometry between keyframes as a pose-graph constraint (true/false)")
      ->capture_default_str();
  cmd->add_option("--correlative-front-end", opt->slam.front_end.correlative,
                  "seed each scan match with a correlative search around the odometry (true/false)")
      ->capture_default_str();
  cmd->add_option("--motion-check-sigmas", opt->slam.motion_check.sigmas,
                  "a scan match may disagree with odometry by this many sigmas of the odometry noise ...")
      ->capture_default_str();
  cmd->add_option("--motion-check-translation", opt->slam.motion_check.translation,
                  "... and at least by this (m) ...")
      ->capture_default_str();
  cmd->add_option("--motion-check-rotation", opt->slam.motion_check.rotation, "... and this (rad)")
      ->capture_default_str();
  cmd->add_option(
         "--motion-check-margin", opt->slam.motion_check.margin,
         "... unless the match explains this much larger a share of the scan than the odometry (< 0: never)")
      ->capture_default_str();
  cmd->add_option(
         "--motion-check-min-share", opt->slam.motion_check.min_share,
         "... and a match it agrees with needs this share of the scan within 5 cm of the submap (0: off)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--motion-check-span", opt->slam.motion_check.span,
                  "the motion check compares with the odometry over this many scans back (1: one step) ...")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--motion-check-span-path", opt->slam.motion_check.span_path,
                  "... and at most this path (m)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  addMapOptions(*cmd, opt->map);
  cmd->callback([opt] { runSlam(*opt); });
}

}  // namespace landscape::cli
