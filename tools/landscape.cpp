// The `landscape` command line: one program, one subcommand per job.
#include <pcl/console/print.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>

#include "commands.h"
#include "landscape/error.h"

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

void checkPosesPerScan(const std::string& trajectory_path, std::size_t poses, std::size_t scans,
                       bool log_ended) {
  if (!log_ended && poses < scans)
    throw InputError(trajectory_path, poses,
                     "the trajectory has " + std::to_string(poses) +
                         " poses but the log has more scans (one pose per scan)");
  if (log_ended && poses != scans)
    throw InputError(trajectory_path, poses,
                     "the trajectory has " + std::to_string(poses) + " poses for a log of " +
                         std::to_string(scans) + " scans (one pose per scan)");
}

bool stderrIsTerminal() { return ::isatty(2) != 0; }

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
  // a file size limit (ulimit -f) makes writes fail (EFBIG) like a full disk, with one message,
  // instead of killing the process mid-write
  std::signal(SIGXFSZ, SIG_IGN);
}

void checkInterrupted() {
  if (g_signal != 0) throw Interrupted(g_signal);
}

namespace {
double nowSeconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}
}  // namespace

Progress::Progress(std::string label, std::size_t total)
    : label_(std::move(label)), total_(total), enabled_(stderrIsTerminal()) {}

void Progress::update(std::size_t done) {
  checkInterrupted();
  const double t = nowSeconds();
  if (started_ < 0.0) started_ = t;
  if (enabled_) {
    // on a terminal: a live line
    if (t - last_ < 0.1) return;
    last_ = t;
    std::cerr << "\r" << label_ << " " << done;
    if (total_ > 0) std::cerr << "/" << total_;
    std::cerr << std::flush;
    return;
  }
  // in a log file: a line every kProgressLogInterval
  if (t - (last_ < 0.0 ? started_ : last_) < kProgressLogInterval) return;
  last_ = t;
  std::cerr << label_ << " " << done;
  if (total_ > 0) std::cerr << "/" << total_;
  std::cerr << " (" << static_cast<long>(t - started_) << " s)\n" << std::flush;
}

void Progress::finish() {
  if (enabled_ && last_ >= 0.0) std::cerr << "\r\033[K" << std::flush;
}

}  // namespace landscape::cli

int main(int argc, char** argv) {
  // PCL's readers print their own messages; the CLI prints one sentence per problem instead.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);

  CLI::App app{"landscape: SLAM among moving people and cars (landscape theory of aggregation)"};
  app.require_subcommand(1);
  landscape::cli::addInfoCommand(app);
  landscape::cli::addConvertCommand(app);
  landscape::cli::addClassifyCommand(app);
  landscape::cli::addRegisterCommand(app);
  landscape::cli::addSlamCommand(app);
  landscape::cli::addMapCommand(app);
  landscape::cli::addSimulateCommand(app);
  landscape::cli::addEvalCommand(app);
  landscape::cli::installInterruptHandlers();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const landscape::cli::Interrupted& e) {
    std::cerr << "\nlandscape: " << e.what() << "\n";
    return 128 + e.signal;
  } catch (const landscape::InputError& e) {
    std::cerr << "landscape: " << e.what() << "\n";
    return 2;
  } catch (const landscape::OutputError& e) {
    std::cerr << "landscape: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "landscape: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "landscape: internal error: " << e.what() << "\n";
    return 1;
  }
  // what went to standard output must have arrived (`info x > /dev/full` exited 0, issue #21)
  std::cout.flush();
  errno = 0;
  if (!std::cout || std::fflush(stdout) != 0 || std::ferror(stdout)) {
    std::cerr << "landscape: cannot write to standard output"
              << (errno ? std::string(": ") + std::strerror(errno) : std::string(" (disk full or closed?)"))
              << "\n";
    return 2;
  }
  return 0;
}
