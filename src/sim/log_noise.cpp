// `landscape simulate noise`: drift added to the poses of a real log, line by line.
#include <cctype>
#include <cstdio>
#include <fstream>
#include <random>

#include "core/atomic_output.h"
#include "core/line_source.h"
#include "landscape/core/error.h"
#include "landscape/core/format.h"
#include "landscape/sim/simulation.h"

namespace landscape::sim {
namespace {

/// Where a line keeps its poses: the field of x of the primary (robot) pose, and of a second pose
/// that moves with it (the laser pose, or CARMEN's corrected copy), -1 when absent.
struct PoseFields {
  int robot = -1, other = -1;
  double scale = 1.0;  // file units per metre (CMU: centimetres)
};

bool equalsIgnoreCase(std::string_view a, const char* b) {
  std::size_t i = 0;
  for (; i < a.size() && b[i]; ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return i == a.size() && !b[i];
}

PoseFields poseFields(Format format, const std::vector<std::string_view>& f, const LineSource& src) {
  PoseFields p;
  if (f.empty()) return p;
  const std::string_view k = f[0];
  if (format == Format::Cmu) {
    p.scale = 100.0;
    if (k == "O" && f.size() == 5) p.robot = 1;
    if (k == "L" && f.size() == 188) {
      p.robot = 1;
      p.other = 4;
    }
  } else if (format == Format::Carmen) {
    if (k == "ODOM" && f.size() >= 4) p.robot = 1;
    if ((k == "FLASER" || k == "RLASER") && f.size() >= 2) {
      const std::size_t n = parseCount(f[1], src, "beam count");
      if (f.size() == n + 11) {
        p.robot = static_cast<int>(n + 5);  // odom_x
        p.other = static_cast<int>(n + 2);  // x (the corrected pose)
      }
    }
    if (k == "ROBOTLASER1" && f.size() > 9) {
      const std::size_t n = parseCount(f[8], src, "beam count");
      if (f.size() > 10 + n) {
        const std::size_t m = parseCount(f[9 + n], src, "remission count");
        if (f.size() == n + m + 24) {
          p.robot = static_cast<int>(13 + n + m);  // robot_x
          p.other = static_cast<int>(10 + n + m);  // laser_x
        }
      }
    }
  } else if (format == Format::Dpslam) {
    if (equalsIgnoreCase(k, "Odometry") && f.size() == 4) p.robot = 1;
  }
  return p;
}

Pose2D readPose(const std::vector<std::string_view>& f, int at, double scale, const LineSource& src) {
  return {parseNumber(f[static_cast<std::size_t>(at)], src, "x") / scale,
          parseNumber(f[static_cast<std::size_t>(at + 1)], src, "y") / scale,
          parseNumber(f[static_cast<std::size_t>(at + 2)], src, "theta")};
}

void writePose(std::vector<std::string>& out, int at, const Pose2D& p, double scale) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6f", p.x * scale);
  out[static_cast<std::size_t>(at)] = buf;
  std::snprintf(buf, sizeof buf, "%.6f", p.y * scale);
  out[static_cast<std::size_t>(at + 1)] = buf;
  std::snprintf(buf, sizeof buf, "%.6f", p.theta);
  out[static_cast<std::size_t>(at + 2)] = buf;
}

}  // namespace

void addOdometryNoise(const std::string& input, const std::string& output, const OdometryNoise& noise,
                      std::uint64_t seed) {
  const Format format = detectFormat(input);
  if (!isLaserLog(format)) throw InputError(input, 0, "not a laser log (CMU, CARMEN or DP-SLAM)");
  // the poses are rewritten in the log's own text lines
  if (format == Format::RosBag)
    throw InputError(input, 0,
                     "a ROS bag: simulate noise rewrites the poses of text logs only (CMU, CARMEN, DP-SLAM)");
  LineSource src(input);
  AtomicFile file(output);
  std::ofstream out(file.temporaryPath(), std::ios::binary);
  if (!out) throw OutputError(output, "cannot create");
  std::mt19937_64 rng(seed);
  std::vector<std::string_view> fields;
  std::vector<std::string> rewritten;
  bool have_previous = false;
  Pose2D previous_true, previous_noisy;
  std::string_view line;
  while (src.next(line)) {
    splitFields(line, fields);
    const PoseFields where = poseFields(format, fields, src);
    if (where.robot < 0) {
      out << line << '\n';
      continue;
    }
    const Pose2D truth = readPose(fields, where.robot, where.scale, src);
    // q_k = q_{k-1} (+) perturb(p_{k-1}^-1 (+) p_k)
    const Pose2D noisy =
        have_previous ? compose(previous_noisy, perturbIncrement(between(previous_true, truth), noise, rng))
                      : truth;
    rewritten.assign(fields.begin(), fields.end());
    writePose(rewritten, where.robot, noisy, where.scale);
    if (where.other >= 0) {
      const Pose2D other = readPose(fields, where.other, where.scale, src);
      writePose(rewritten, where.other, compose(noisy, between(truth, other)), where.scale);
    }
    for (std::size_t i = 0; i < rewritten.size(); ++i) out << (i ? " " : "") << rewritten[i];
    out << '\n';
    previous_true = truth;
    previous_noisy = noisy;
    have_previous = true;
  }
  out.flush();
  if (!out) throw OutputError(output, "write failed (disk full?)");
  out.close();
  file.commit();
}

}  // namespace landscape::sim
