#pragma once
/// \file sequence_classifier.h  Classifies a stream of 3D frames (a DynamicMap or KITTI sequence)
/// with the LandscapeFilter, each frame against a window of its neighbours, on voxel nodes.

#include <deque>
#include <functional>
#include <memory>
#include <vector>

#include "landscape/classifier/ground.h"
#include "landscape/core/labels.h"
#include "landscape/core/windowed_stream.h"
#include "landscape/filters/landscape_filter.h"
#include "landscape/io/frame_reader.h"
#include "landscape/io/lidar.h"

namespace landscape {

/// Default window of a 3D sequence: 24 other frames (1.2 s either side at 10 Hz): a walker at
/// 1 m/s must leave its place for the free-space evidence to see through it (hall, per point:
/// recall 81 % with 16 frames, 91 % with 24, 93 % with 32 at 1.2x the time).
constexpr std::size_t kDefaultFrameWindow = 24;
/// Default frames between two window frames of a 3D sequence (1: every frame).
constexpr std::size_t kDefaultFrameStride = 1;
/// Default node voxel of a 3D sequence (m): a 32 x 1024 street frame becomes about 5e3 nodes.
constexpr double kDefaultNodeVoxel = 0.3;

/// The classifier's defaults for a spinning 3D LiDAR (the 2D defaults assume a planar scan).
ClassifierParams sequenceClassifierDefaults();

/// \brief The settings of a 3D sequence's classification.
struct SequenceClassifierParams {
  ClassifierParams classifier = sequenceClassifierDefaults();
  std::size_t window = kDefaultFrameWindow;           ///< other frames in each window
  std::size_t stride = kDefaultFrameStride;           ///< frames between two window frames
  bool online = false;                                ///< earlier frames only
  double node_voxel = kDefaultNodeVoxel;              ///< m
  double ground_threshold = kDefaultGroundThreshold;  ///< m (0: no ground segmentation)
  /// The LiDAR's beams for the free-space evidence (0 rings: none); kDefaultLidarBeams by default.
  std::size_t rings = kDefaultLidarBeams.rings;
  std::size_t columns = kDefaultLidarBeams.columns;
  double elevation_min = kDefaultLidarBeams.elevation_min;  ///< rad
  double elevation_max = kDefaultLidarBeams.elevation_max;  ///< rad
};

/// \brief A frame with the label of every point (Static or Dynamic).
struct ClassifiedFrame {
  Frame frame;
  std::vector<Label> labels;
  std::vector<Evidence> evidence;  ///< what decided each point's label
  WindowResult window;             ///< what the window's classification found (node counts, reliability)
  double milliseconds = 0;         ///< classification time of this frame (nodes, tracks, graph, solve)
};

/// Sets `filter` to the settings of a sequence's classification (classifier, node voxel, ground,
/// range image): what FrameStreamClassifier uses, for a filter of one's own.
template <typename PointT>
void configureFilter(LandscapeFilter<PointT>& filter, const SequenceClassifierParams& params) {
  filter.setParams(params.classifier);
  filter.setNodeVoxelSize(params.node_voxel);
  filter.setGroundThreshold(params.ground_threshold);
  filter.setRangeImage(params.rings, static_cast<float>(params.elevation_min),
                       static_cast<float>(params.elevation_max), params.columns);
}

/// \brief Feeds frames in order; hands each one back once its window is complete (online: at
/// once). Near the ends of the sequence the window takes what exists.
class FrameStreamClassifier {
 public:
  explicit FrameStreamClassifier(const SequenceClassifierParams& params);
  void push(Frame frame, std::vector<ClassifiedFrame>& ready);
  void finish(std::vector<ClassifiedFrame>& ready);

 private:
  using Stream = WindowedStream<std::shared_ptr<Frame>>;
  void classify(const std::shared_ptr<Frame>& frame, const Stream::Window& window,
                std::vector<ClassifiedFrame>& ready);

  SequenceClassifierParams params_;
  Stream stream_;
  // one filter for each residue of the frame index modulo the stride: a window holds frames of
  // its reference's residue only, so each filter's cache of indexed frames serves the next window
  std::vector<std::unique_ptr<LandscapeFilter<BeamPoint>>> filters_;
  std::size_t classified_ = 0;  ///< frames handed over so far
};

/// Streams every frame of `reader` through `classifier` (finishing at the end of the sequence)
/// and hands each classified frame, in order, to `on_frame` (the 3D classifyStream).
void classifyFrames(FrameReader& reader, FrameStreamClassifier& classifier,
                    const std::function<void(ClassifiedFrame&)>& on_frame);

}  // namespace landscape
