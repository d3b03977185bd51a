// The helpers the subcommands share (commands.h): option builders, checks, SIGINT handling.

#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "commands.h"
#include "landscape/core/error.h"
#include "landscape/core/progress.h"

namespace landscape::cli {

void addFormatOption(CLI::App& command, Format& format) {
  std::string names;
  for (const auto& n : formatNames()) names += (names.empty() ? "" : ", ") + n;
  command
      .add_option_function<std::string>(
          "--format", [&format](const std::string& name) { format = parseFormat(name); },
          "input format, detected from the content by default: " + names)
      ->check(CLI::IsMember(formatNames()));
}

CLI::Validator autoOrNumber(double min, const std::string& unit) {
  return CLI::Validator(
      [min, unit](std::string& value) -> std::string {
        if (value == kAuto) return {};
        char* end = nullptr;
        const double v = std::strtod(value.c_str(), &end);
        if (end != value.c_str() && *end == '\0' && std::isfinite(v) && v >= min) return {};
        char least[32];
        std::snprintf(least, sizeof least, "%g", min);
        const std::string bound =
            std::isfinite(min) ? " of at least " + std::string(least) + " " + unit : " (" + unit + ")";
        return "'" + value + "' is neither " + kAuto + " nor a number" + bound;
      },
      "AUTO|NUMBER");
}

void addLogOptions(CLI::App& command, Format& format, BagTopics& topics) {
  addFormatOption(command, format);
  command.add_option("--scan-topic", topics.scan_topic,
                     "ROS bag: the sensor_msgs/LaserScan topic (default: the bag's only one)");
  command.add_option("--odom-topic", topics.odom_topic,
                     "ROS bag: the nav_msgs/Odometry topic (default: the bag's only one, else /tf)");
}

void addPointsFrameOption(CLI::App& command, PointsFrame& points) {
  command
      .add_option_function<std::string>(
          "--points-frame", [&points](const std::string& name) { points = parsePointsFrame(name); },
          "3D sequence: the frame of its clouds' points. auto: world for DynamicMap (the benchmark's "
          "convention; VIEWPOINT is the rays' origin), sensor for KITTI and cloud folders; sensor: "
          "VIEWPOINT / trajectory.tum move the points into the world (PCL's convention)")
      ->check(CLI::IsMember(pointsFrameNames()))
      ->default_str(pointsFrameName(PointsFrame::Auto));
}

void addWindowEvidenceOptions(CLI::App& command, ClassifierParams& params) {
  command
      .add_option("--window-reach", params.window_reach,
                  "m: window scans whose sensor is farther from the reference's are left out (0: no limit)")
      ->capture_default_str();
  command
      .add_option("--min-window", params.min_window,
                  "fewer window scans within reach (and aligned): the window abstains, every point static")
      ->capture_default_str();
}

namespace {
volatile std::sig_atomic_t g_signal = 0;

extern "C" void onInterrupt(int sig) {
  if (g_signal != 0) {  // a second signal: stop at once
    std::signal(sig, SIG_DFL);
    std::raise(sig);
  }
  g_signal = sig;
}
}  // namespace

Interrupted::Interrupted(int sig)
    : std::runtime_error(std::string("interrupted by ") + (sig == SIGINT ? "SIGINT" : "SIGTERM") +
                         "; no output was written (partial files removed)"),
      signal(sig) {}

void installInterruptHandlers() {
  std::signal(SIGINT, onInterrupt);
  std::signal(SIGTERM, onInterrupt);
  landscape::setInterruptCheck(&checkInterrupted);
  landscape::setProgressOutput(landscape::ProgressOutput::Stderr);
  // a file size limit (ulimit -f) makes writes fail (EFBIG) like a full disk, with one message,
  // instead of killing the process mid-write
  std::signal(SIGXFSZ, SIG_IGN);
}

void checkInterrupted() {
  if (g_signal != 0) throw Interrupted(g_signal);
}

}  // namespace landscape::cli
