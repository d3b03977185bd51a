#include "landscape/sequence_classifier.h"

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
    : params_(params),
      before_(params.online ? params.window : params.window / 2),
      after_(params.online ? 0 : params.window - params.window / 2) {
  filter_.setParams(params.classifier);
  filter_.setNodeVoxelSize(params.node_voxel);
  filter_.setGroundThreshold(params.ground_threshold);
  filter_.setRangeImage(params.rings, static_cast<float>(params.elevation_min), static_cast<float>(params.elevation_max),
                        params.columns);
}

void FrameStreamClassifier::push(Frame frame, std::vector<ClassifiedFrame>& ready) {
  frames_.push_back(std::make_shared<Frame>(std::move(frame)));
  while (next_ + after_ < frames_.size()) classify(next_++, ready);
  trim();
}

void FrameStreamClassifier::finish(std::vector<ClassifiedFrame>& ready) {
  while (next_ < frames_.size()) classify(next_++, ready);
  trim();
}

void FrameStreamClassifier::trim() {
  // as ScanStreamClassifier::trim: before_ frames, plus after_ spare for the sequence's end
  while (next_ > before_ + after_) {
    frames_.pop_front();
    --next_;
  }
}

void FrameStreamClassifier::classify(std::size_t position, std::vector<ClassifiedFrame>& ready) {
  const auto started = std::chrono::steady_clock::now();
  const std::size_t window_size = params_.window;
  const std::size_t have_before = position, have_after = frames_.size() - 1 - position;
  std::size_t take_after = std::min(after_, have_after);
  const std::size_t take_before = std::min(have_before, window_size - take_after);
  take_after = std::min(have_after, window_size - take_before);
  // the window clouds share the frames' storage (aliasing shared_ptr: no copy)
  std::vector<Cloud::ConstPtr> window;
  std::vector<int> offsets;
  auto cloudOf = [this](std::size_t i) { return Cloud::ConstPtr(frames_[i], &frames_[i]->cloud); };
  for (std::size_t a = 1; a <= take_before; ++a) {
    window.push_back(cloudOf(position - a));
    offsets.push_back(-static_cast<int>(a));
  }
  for (std::size_t a = 1; a <= take_after; ++a) {
    window.push_back(cloudOf(position + a));
    offsets.push_back(static_cast<int>(a));
  }
  filter_.setInputCloud(cloudOf(position));
  filter_.setWindow(window);
  filter_.setWindowOffsets(offsets);
  pcl::Indices kept;  // the indices overload: no copy of the static points (the labels are all we want)
  filter_.filter(kept);
  ClassifiedFrame out;
  out.frame = *frames_[position];
  out.labels.assign(out.frame.cloud.size(), Label::Static);
  for (const auto i : *filter_.getRemovedIndices()) {
    const BeamPoint& p = out.frame.cloud[static_cast<std::size_t>(i)];
    const bool finite = std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
    out.labels[static_cast<std::size_t>(i)] = finite ? Label::Dynamic : Label::Invalid;
  }
  out.evidence = filter_.getEvidence();
  out.window = filter_.getWindowResult();
  out.milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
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
