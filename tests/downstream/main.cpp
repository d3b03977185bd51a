// Reads a laser log through the installed library and prints the scan count.
#include <iostream>

#include <pcl/point_cloud.h>

#include "landscape/log_reader.h"
#include "landscape/scan_cloud.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: downstream_app LOG\n";
    return 2;
  }
  auto reader = landscape::openLog(argv[1]);
  landscape::Scan scan;
  pcl::PointCloud<landscape::BeamPoint> cloud;
  std::size_t scans = 0, points = 0;
  while (reader->next(scan)) {
    landscape::scanToCloud(scan, cloud);
    ++scans;
    points += cloud.size();
  }
  std::cout << "scans " << scans << " points " << points << "\n";
  return scans > 0 ? 0 : 1;
}
