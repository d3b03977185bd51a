// Uses the installed library: reads a laser log and filters each scan with the PCL filter
// against the scans before it; prints the counts.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <iostream>

#include "landscape/filters/landscape_filter.h"
#include "landscape/io/log_reader.h"
#include "landscape/io/scan_cloud.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: downstream_app LOG\n";
    return 2;
  }
  auto reader = landscape::openLog(argv[1]);
  landscape::Scan scan;
  landscape::LandscapeStream<pcl::PointXYZ> stream(5);
  std::size_t scans = 0, points = 0, kept = 0;
  while (reader->next(scan) && scans < 100) {
    auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    landscape::scanToCloud(scan, *cloud);
    pcl::PointCloud<pcl::PointXYZ> static_points;
    stream.filter(cloud, static_points);
    ++scans;
    points += cloud->size();
    kept += static_points.size();
  }
  std::cout << "scans " << scans << " points " << points << " static " << kept << "\n";
  return scans > 0 && kept > 0 && kept <= points ? 0 : 1;
}
