#include "landscape/classifier/sequence_classifier.h"

#include <chrono>

namespace landscape {

ClassifierParams sequenceClassifierDefaults() {
  ClassifierParams p;
  // a spinning LiDAR's coarser step is its elevation step (32 rings over 40 deg: 1.25 deg)
  p.angular_resolution = 0.022;
  // objects move as one: voxel nodes of one object touch across a voxel diagonal (0.3 m voxels),
  // and a car (4.5 x 1.8 x 1.5 m) is the largest object that moves
  p.object_gap = 0.45;
  p.object_extent = 5.5;
  // a sequence's poses are the map's (DynamicMap, KITTI): no window alignment (hall: the same
  // recall, half the time); --align-window for poses from odometry
  p.align_window = false;
  // a car's LiDAR moves 1 m a frame and its frames overlap across tens of metres
  p.window_reach = 0.0;
  // voxel nodes (0.3 m) lie farther apart than the 2D inlier distance: no alignment check
  p.min_alignment_share = 0.0;
  return p;
}

FrameStreamClassifier::FrameStreamClassifier(const SequenceClassifierParams& params)
    : params_(params), stream_(params.window, params.online, params.stride) {
  for (std::size_t r = 0; r < stream_.stride(); ++r) {
    filters_.push_back(std::make_unique<LandscapeFilter<BeamPoint>>(true));
    configureFilter(*filters_.back(), params);
  }
}

void FrameStreamClassifier::push(Frame frame, std::vector<ClassifiedFrame>& ready) {
  stream_.push(std::make_shared<Frame>(std::move(frame)),
               [&](const auto& f, const Stream::Window& w) { classify(f, w, ready); });
}

void FrameStreamClassifier::finish(std::vector<ClassifiedFrame>& ready) {
  stream_.finish([&](const auto& f, const Stream::Window& w) { classify(f, w, ready); });
}

void FrameStreamClassifier::classify(const std::shared_ptr<Frame>& frame, const Stream::Window& w,
                                     std::vector<ClassifiedFrame>& ready) {
  const auto started = std::chrono::steady_clock::now();
  // the window clouds share the frames' storage (aliasing shared_ptr: no copy)
  auto cloudOf = [](const std::shared_ptr<Frame>& f) { return Cloud::ConstPtr(f, &f->cloud); };
  std::vector<Cloud::ConstPtr> window;
  for (const auto* item : w.items) window.push_back(cloudOf(*item));
  const std::vector<int>& offsets = w.offsets;
  LandscapeFilter<BeamPoint>& filter = *filters_[classified_++ % filters_.size()];
  filter.setInputCloud(cloudOf(frame));
  filter.setWindow(window);
  filter.setWindowOffsets(offsets);
  pcl::Indices kept;  // the indices overload: no copy of the static points (the labels are all we want)
  filter.filter(kept);
  ClassifiedFrame out;
  out.frame = *frame;
  out.labels.assign(out.frame.cloud.size(), Label::Static);
  for (const auto i : *filter.getRemovedIndices()) {
    const BeamPoint& p = out.frame.cloud[static_cast<std::size_t>(i)];
    const bool finite = std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
    out.labels[static_cast<std::size_t>(i)] = finite ? Label::Dynamic : Label::Invalid;
  }
  out.evidence = filter.getEvidence();
  out.window = filter.getWindowResult();
  out.milliseconds =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  ready.push_back(std::move(out));
}

void classifyFrames(FrameReader& reader, FrameStreamClassifier& classifier,
                    const std::function<void(ClassifiedFrame&)>& on_frame) {
  std::vector<ClassifiedFrame> ready;
  auto hand_over = [&] {
    for (auto& c : ready) on_frame(c);
    ready.clear();
  };
  Frame frame;
  while (reader.next(frame)) {
    classifier.push(std::move(frame), ready);
    hand_over();
  }
  classifier.finish(ready);
  hand_over();
}

}  // namespace landscape
