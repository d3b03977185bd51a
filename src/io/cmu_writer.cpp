#include "landscape/io/cmu_writer.h"

#include <cmath>
#include <cstdio>

namespace landscape {

void appendCmuOdometry(std::string& log, const Pose2D& odometry, double t) {
  char line[128];
  std::snprintf(line, sizeof line, "O %.6f %.6f %.6f %.6f\n", odometry.x * 100.0, odometry.y * 100.0,
                odometry.theta, t);
  log += line;
}

void appendCmuScan(std::string& log, const Pose2D& odometry, const Pose2D& laser,
                   const std::vector<double>& ranges, double t) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "L %.6f %.6f %.6f %.6f %.6f %.6f", odometry.x * 100.0, odometry.y * 100.0,
                odometry.theta, laser.x * 100.0, laser.y * 100.0, laser.theta);
  log += buf;
  for (double r : ranges) {
    log += ' ';
    log += std::to_string(static_cast<long>(std::lround(r * 100.0)));
  }
  std::snprintf(buf, sizeof buf, " %.6f\n", t);
  log += buf;
}

}  // namespace landscape
