// The LandscapeFilter called from C++ on one frame of a sequence against the other frames, with
// the settings the Python package's LandscapeFilter() uses (SequenceClassifierParams{}): a fresh
// filter per call, the clouds built from the frames' points and poses first, as the Python
// binding does. Prints the milliseconds of each call after a first one that warms the process up,
// one per line (scripts/bench-python reads
// them and runs the same call from Python beside it).
//   bench_filter_call SEQUENCE REFERENCE CALLS
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "landscape/classifier/sequence_classifier.h"
#include "landscape/io/frame_reader.h"

using namespace landscape;

namespace {
/// The frame's points as a PointXYZ cloud at its pose (what the binding builds from numpy).
pcl::PointCloud<pcl::PointXYZ>::Ptr xyzCloud(const Cloud& frame) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(frame.size());
  for (const auto& p : frame) cloud->push_back({p.x, p.y, p.z});
  cloud->width = static_cast<std::uint32_t>(cloud->size());
  cloud->height = 1;
  cloud->sensor_origin_ = frame.sensor_origin_;
  cloud->sensor_orientation_ = frame.sensor_orientation_;
  return cloud;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: bench_filter_call SEQUENCE REFERENCE CALLS\n");
    return 2;
  }
  const std::size_t reference = std::strtoul(argv[2], nullptr, 10);
  const int calls = std::atoi(argv[3]);
  FrameReader reader(argv[1], Format::DynamicMap);
  std::vector<Cloud> frames;
  Frame frame;
  while (reader.next(frame)) frames.push_back(frame.cloud);
  if (reference >= frames.size()) {
    std::fprintf(stderr, "bench_filter_call: no frame %zu\n", reference);
    return 2;
  }
  for (int c = -1; c < calls; ++c) {  // call -1 warms the process up (allocator, caches): not printed
    const auto t0 = std::chrono::steady_clock::now();
    const auto input = xyzCloud(frames[reference]);
    std::vector<pcl::PointCloud<pcl::PointXYZ>::ConstPtr> window;
    for (std::size_t i = 0; i < frames.size(); ++i)
      if (i != reference) window.push_back(xyzCloud(frames[i]));
    LandscapeFilter<pcl::PointXYZ> filter(false);
    configureFilter(filter, SequenceClassifierParams{});
    filter.setInputCloud(input);
    filter.setWindow(window);
    pcl::Indices kept;
    filter.filter(kept);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (c >= 0) std::printf("%.3f %zu\n", ms, kept.size());
  }
  return 0;
}
