// `landscape convert FILE --out DIR`: one PCD per scan (VIEWPOINT = sensor pose; --dynamicmap:
// the benchmark's pcd/NNNNNN.pcd with world-frame points) and, with --merged, all scans in the
// odometry frame in one PCD.
#include <cstdio>
#include <iostream>

#include "commands.h"
#include "core/atomic_output.h"
#include "landscape/io/frame_reader.h"

namespace landscape::cli {
namespace {

struct ConvertOptions {
  std::string input;
  std::string out;
  Format format = Format::Auto;
  BagTopics topics;
  PointsFrame points_frame = PointsFrame::Auto;
  bool merged = false;
  bool dynamicmap = false;  ///< the KTH DynamicMap benchmark's layout: pcd/NNNNNN.pcd, world-frame points
};

std::string frameName(std::size_t index) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06zu.pcd", index);
  return name;
}

/// Appends `frame` mapped into the odometry frame by its sensor pose.
void appendInOdometryFrame(const Cloud& frame, Cloud& merged) { merged += inWorldFrame(frame); }

void runConvert(const ConvertOptions& opt) {
  FrameReader reader(opt.input, opt.format, opt.topics, opt.points_frame);
  StagedFolder out(opt.out);  // every file appears together, or none does
  Cloud merged;
  Frame frame;
  std::size_t frames = 0, points = 0;
  Progress progress("convert: frame", reader.knownFrameCount());
  while (reader.next(frame)) {
    if (opt.dynamicmap) {
      savePcdAtomic(out.stagedPath("pcd/" + frameName(frame.index)), inWorldFrame(frame.cloud));
    } else {
      savePcdAtomic(out.stagedPath(frameName(frame.index)), frame.cloud);
    }
    if (opt.merged) appendInOdometryFrame(frame.cloud, merged);
    ++frames;
    points += frame.cloud.size();
    progress.update(frames);
  }
  progress.finish();
  if (opt.merged) {
    merged.sensor_origin_.setZero();
    merged.sensor_orientation_.setIdentity();
    merged.width = static_cast<std::uint32_t>(merged.size());
    merged.height = 1;
    savePcdAtomic(out.stagedPath("merged.pcd"), merged);
  }
  out.commit();
  std::cout << "converted " << frames << " frames (" << points << " points, " << formatName(reader.format())
            << ") into " << opt.out << (opt.dynamicmap ? "/pcd/NNNNNN.pcd" : "/NNNNNN.pcd")
            << (opt.merged ? " and merged.pcd" : "") << "\n";
}

}  // namespace

void addConvertCommand(CLI::App& app) {
  auto opt = std::make_shared<ConvertOptions>();
  CLI::App* cmd = app.add_subcommand("convert", "write one PCD per scan (VIEWPOINT = sensor pose)");
  cmd->add_option("input", opt->input,
                  "laser log, cloud or 3D sequence folder (DynamicMap, KITTI, clouds + trajectory.tum)")
      ->required();
  cmd->add_option("--out", opt->out, "output folder (created if missing)")->required();
  addLogOptions(*cmd, opt->format, opt->topics);
  addPointsFrameOption(*cmd, opt->points_frame);
  cmd->add_flag("--merged", opt->merged, "also write merged.pcd: every scan in the odometry frame");
  cmd->add_flag("--dynamicmap", opt->dynamicmap,
                "write the KTH DynamicMap benchmark's layout: pcd/NNNNNN.pcd with world-frame points, the "
                "sensor pose in VIEWPOINT (what DUFOMap and the benchmark's other methods read)");
  cmd->callback([opt] { runConvert(*opt); });
}

}  // namespace landscape::cli
