// SLAM over a 3D sequence (see sequence_slam.h).
#include "landscape/pipeline/sequence_slam.h"

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/atomic_output.h"
#include "landscape/classifier/sequence_classifier.h"
#include "landscape/core/error.h"
#include "landscape/core/progress.h"
#include "landscape/viz/image.h"
#include "pipeline/common.h"

namespace landscape {

SequenceSlamResult SequenceSlamPipeline::run(const std::string& input, const std::string& out_folder) {
  const auto started = std::chrono::steady_clock::now();
  SequenceSlamParams p = params_;
  const Format format = p.format == Format::Auto ? detectFormat(input) : p.format;
  if (!isSequenceInput(input, format, p.topics))
    throw InputError(input, 0, "not a 3D sequence (" + formatName(format) + ")");
  resolveResolution(p.map, true);
  FrameReader reader(input, format, p.topics, p.points_frame);
  StagedFolder out(out_folder);
  ChosenBeams beams = chooseBeams(p.sequence, firstFrame(input, format, p.points_frame, p.topics));
  beams.params.classifier.align_window = true;  // VIEWPOINT is odometry here
  FrameStreamClassifier classifier(beams.params);
  Slam3D slam(p.slam);
  resolveMaxRange(p.map, nullptr);
  OccupancyMapBuilder builder(p.map.map);
  const double thin = mapPointsVoxel(p.map.map.resolution);
  VoxelPoints kept(thin), removed(thin);
  SequenceSlamResult r;
  Trajectory3& trajectory = r.trajectory;
  Progress progress("slam: frame", reader.knownFrameCount());
  auto process = [&](const Frame& frame, const std::vector<Label>* labels) {
    const Cloud& cloud = frame.cloud;
    std::vector<Eigen::Vector3f> statics, movers;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Eigen::Vector3f q(cloud[i].x, cloud[i].y, cloud[i].z);
      if (!q.allFinite()) continue;
      ((labels && (*labels)[i] == Label::Dynamic) ? movers : statics).push_back(q);
    }
    const Eigen::Isometry3d odometry = sensorPose(cloud);  // VIEWPOINT is the odometry
    const Eigen::Isometry3d pose = p.odometry_only ? odometry : slam.add(statics, odometry);
    trajectory.push_back({frame.timestamp, pose});
    const auto t0 = std::chrono::steady_clock::now();
    const Eigen::Isometry3f T = pose.cast<float>();
    for (auto& q : statics) kept.add(q = T * q);
    for (const auto& q : movers) removed.add(T * q);
    builder.insert(statics, {}, pose.translation().cast<float>());
    r.insert_ms += msSince(t0);
    r.points += cloud.size();
    r.dynamic_points += movers.size();
    progress.update(++r.frames);
  };
  Frame frame;
  if (!p.filter) {
    while (reader.next(frame)) process(frame, nullptr);
  } else {
    classifyFrames(reader, classifier, [&](const ClassifiedFrame& c) {
      r.classify_ms += c.milliseconds;
      process(c.frame, &c.labels);
    });
  }
  progress.finish();
  checkInterrupt();
  // the trajectory in the sequence's frame, like map.bt and the clouds; stamped by the frames'
  // own times where they carry them
  if (!reader.hasStamps()) {
    for (std::size_t i = 0; i < trajectory.size(); ++i)
      trajectory[i].t = static_cast<double>(i) / p.scan_rate;
    r.stamps_invented = true;
    char text[256];
    std::snprintf(
        text, sizeof text,
        "%s: the frames carry no time stamps; trajectory.tum is stamped at %g frames/s (--scan-rate)",
        input.c_str(), p.scan_rate);
    warningsOrStderr(p.warnings)(text);
  }
  writeTum(out.stagedPath("trajectory.tum"), trajectory);
  if (p.trajectory_format == TrajectoryFormat::Kitti)
    writeKittiPoses(out.stagedPath("trajectory.txt"), trajectory);
  octomap::OcTree& tree = builder.tree();
  writeOctree(tree, out.stagedPath("map.bt"));
  if (p.map.ot) writeOctree(tree, out.stagedPath("map.ot"));
  writeMapPoints(out.stagedPath("static_points.pcd"), out.finalPath("static_points.pcd"), kept);
  writeMapPoints(out.stagedPath("removed_points.pcd"), out.finalPath("removed_points.pcd"), removed);
  if (p.map.png) {
    std::vector<Eigen::Vector3f> path;
    for (const auto& s : trajectory) path.push_back(s.pose.translation().cast<float>());
    topDownImage(kept.points(), p.map.png_dynamic ? removed.points() : std::vector<Eigen::Vector3f>{}, path,
                 p.map.map.resolution)
        .writePng(out.stagedPath("map.png"));
  }
  r.keyframes = slam.keyframes();
  r.registrations_rejected = slam.rejected();
  r.register_ms = slam.registrationMilliseconds();
  r.total_ms = msSince(started);
  nlohmann::json summary = {{"input", input},
                            {"frames", r.frames},
                            {"points", r.points},
                            {"dynamic_points", r.dynamic_points},
                            {"filter", p.filter},
                            {"odometry_only", p.odometry_only},
                            {"keyframes", r.keyframes},
                            {"registrations_rejected", r.registrations_rejected},
                            {"time_ms",
                             {{"classify", r.classify_ms},
                              {"register", r.register_ms},
                              {"insert", r.insert_ms},
                              {"total", r.total_ms}}},
                            {"map",
                             {{"resolution_m", tree.getResolution()},
                              {"leaves", tree.getNumLeafNodes()},
                              {"static_points", kept.size()}}}};
  if (p.filter) summary["lidar"] = beamsJson(beams);
  r.summary_json = summary.dump(2) + "\n";
  writeTextAtomic(out.stagedPath("summary.json"), r.summary_json);
  out.commit();
  return r;
}

}  // namespace landscape
