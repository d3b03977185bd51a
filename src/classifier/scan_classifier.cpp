#include "landscape/classifier/scan_classifier.h"

#include <chrono>
#include <limits>

#include "landscape/io/scan_cloud.h"
#include "landscape/registration/registration.h"

namespace landscape {

void scanPoints(const Scan& scan, std::vector<Eigen::Vector3f>& points, std::vector<int>& beams) {
  const auto& directions = beamDirections(scan);
  points.clear();
  beams.clear();
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (!scan.hasReturn(i)) continue;
    points.emplace_back(scan.ranges[i] * directions[i].x(), scan.ranges[i] * directions[i].y(), 0.0f);
    beams.push_back(static_cast<int>(i));
  }
}

namespace {

/// m: how far off the line through its neighbours a point of a straight surface may lie (range noise)
constexpr float kStraightLineTolerance = 0.03f;

/// Points a, p, b of three consecutive beams on one line, p between a and b: p lies within
/// kStraightLineTolerance of the line through a and b.
bool collinear(const Eigen::Vector3f& a3, const Eigen::Vector3f& p3, const Eigen::Vector3f& b3) {
  const Eigen::Vector2f a = a3.head<2>(), p = p3.head<2>(), b = b3.head<2>();
  const Eigen::Vector2f ab = b - a;
  const float length = ab.norm();
  if (length <= 0.0f || (a - p).dot(b - p) >= 0.0f) return false;  // p not between a and b
  return std::abs(ab.x() * (p.y() - a.y()) - ab.y() * (p.x() - a.x())) / length <= kStraightLineTolerance;
}

/// Point k on a straight surface with the points of consecutive beams around it: k in the middle
/// of three, or at either end (the last return before the surface leaves the range).
bool onStraightSurface(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& beams,
                       std::size_t k) {
  auto consecutive = [&](std::size_t first) {  // beams first, first + 1, first + 2 all returned
    return first + 2 < points.size() && beams[first + 1] - beams[first] == 1 &&
           beams[first + 2] - beams[first + 1] == 1;
  };
  for (std::size_t first = k >= 2 ? k - 2 : 0; first <= k; ++first)
    if (consecutive(first) && collinear(points[first], points[first + 1], points[first + 2])) return true;
  return false;
}

}  // namespace

std::unique_ptr<IndexedScan> indexScan(const Scan& scan, std::vector<int>* beams_out) {
  std::vector<Eigen::Vector3f> points;
  std::vector<int> beams;
  scanPoints(scan, points, beams);
  // Sampling distance along the surface: gaps to the adjacent beams' points, where they are on
  // the same surface: a gap below 8 beam steps at that range (incidence up to ~83 deg), or, at a
  // more grazing incidence, up to 32 steps (~88 deg) when the point and the points of two more
  // consecutive beams lie on one line (a wall seen edge-on; a depth step between two surfaces,
  // a leg in front of a wall, is not).
  const float step = std::abs(scan.angle_increment);
  std::vector<float> spacing(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    const float r = points[k].norm();
    float s = r * step;
    const float same_surface = 8.0f * r * step + 0.02f, edge_on = 32.0f * r * step + 0.02f;
    int straight = -1;  // onStraightSurface, asked only for a gap beyond same_surface
    for (std::size_t n : {k - 1, k + 1}) {
      if (n >= points.size() || std::abs(beams[n] - beams[k]) != 1) continue;  // k - 1 wraps for k = 0
      const float gap = (points[n] - points[k]).norm();
      if (gap >= same_surface) {
        if (gap >= edge_on) continue;
        if (straight < 0) straight = onStraightSurface(points, beams, k) ? 1 : 0;
        if (straight == 0) continue;
      }
      s = std::max(s, gap);
    }
    spacing[k] = s;
  }
  auto index = std::make_unique<IndexedScan>(std::move(points), toIsometry3d(scan.sensor));
  index->setSpacing(std::move(spacing));
  IndexedScan::Beams geometry;
  geometry.angle_min = scan.angle_min;
  geometry.angle_increment = scan.angle_increment;
  geometry.ranges.resize(scan.size());
  for (std::size_t i = 0; i < scan.size(); ++i)
    geometry.ranges[i] = scan.hasReturn(i) ? scan.ranges[i] : std::numeric_limits<float>::infinity();
  index->setBeams(std::move(geometry));
  if (beams_out) *beams_out = std::move(beams);
  return index;
}

void classifyStream(LogReader& reader, ScanStreamClassifier& classifier,
                    const std::function<void(const ClassifiedScan&)>& on_scan) {
  std::vector<ClassifiedScan> ready;
  auto hand_over = [&] {
    for (const auto& c : ready) on_scan(c);
    ready.clear();
  };
  Scan scan;
  while (reader.next(scan)) {
    classifier.push(scan, ready);
    hand_over();
  }
  classifier.finish(ready);
  hand_over();
}

struct ScanStreamClassifier::Entry {
  Scan scan;
  std::vector<int> beams;
  std::unique_ptr<IndexedScan> index;
};

ScanStreamClassifier::ScanStreamClassifier(const ClassifierParams& params, std::size_t window, bool online)
    : params_(params), stream_(window, online) {}

ScanStreamClassifier::~ScanStreamClassifier() = default;

namespace {
/// How far a scan match must disagree with the odometry step to replace it (m, rad): several
/// times what the simulated scenes' worst odometry errs in one scan.
constexpr double kChainTranslation = 0.05;
constexpr double kChainRotation = 0.03;
}  // namespace

Pose2D ScanStreamClassifier::chainedPose(const Scan& scan, const std::vector<Eigen::Vector3f>& points) {
  Pose2D pose = scan.sensor;
  if (have_previous_) {
    // the odometry step between the two sensors, refined by point-to-line ICP of this scan onto
    // the previous one (both in their sensor frames)
    const Pose2D step = between(previous_sensor_, scan.sensor);
    Pose2D refined = step;
    if (points.size() >= 20 && previous_points_.size() >= 20) {
      RegistrationParams st;
      st.method = RegistrationMethod::Plane;
      st.planar = true;
      st.max_distance = params_.gate_radius;
      st.neighbours = 8;
      st.max_iterations = 30;
      st.huber = 0.1;
      const RegistrationResult r = registerClouds(points, previous_points_, st, toIsometry3d(step));
      const Eigen::Isometry3d& T = r.T_target_source;
      const Pose2D matched{T.translation().x(), T.translation().y(),
                           std::atan2(T.linear()(1, 0), T.linear()(0, 0))};
      // the odometry is the better local estimate where the two agree (the simulated scenes); the
      // match replaces it only where it clearly says otherwise (fr079's backward runs)
      const Pose2D disagreement = between(step, matched);
      const bool differs = std::hypot(disagreement.x, disagreement.y) > kChainTranslation ||
                           std::abs(disagreement.theta) > kChainRotation;
      if (r.inlier_ratio >= 0.5 && differs) refined = matched;
    }
    pose = compose(previous_pose_, refined);
  }
  have_previous_ = true;
  previous_sensor_ = scan.sensor;
  previous_pose_ = pose;
  previous_points_ = points;
  return pose;
}

void ScanStreamClassifier::push(const Scan& scan, std::vector<ClassifiedScan>& ready) {
  auto e = std::make_unique<Entry>();
  e->scan = scan;
  e->index = indexScan(scan, &e->beams);
  if (params_.chain_scans)
    e->index->setMatchedPose(toIsometry3d(chainedPose(scan, e->index->sensorPoints())));
  stream_.push(std::move(e), [&](const auto& ref, const Stream::Window& w) { classify(*ref, w, ready); });
}

void ScanStreamClassifier::finish(std::vector<ClassifiedScan>& ready) {
  stream_.finish([&](const auto& ref, const Stream::Window& w) { classify(*ref, w, ready); });
}

void ScanStreamClassifier::classify(const Entry& ref, const Stream::Window& w,
                                    std::vector<ClassifiedScan>& ready) {
  const auto started = std::chrono::steady_clock::now();
  std::vector<const IndexedScan*> window;
  for (const auto* item : w.items) window.push_back((*item)->index.get());
  const std::vector<int>& offsets = w.offsets;
  ClassifiedScan out;
  out.window = classifyWindow(*ref.index, window, offsets, params_);
  out.scan = ref.scan;
  out.beam_labels.assign(ref.scan.size(), Label::Invalid);
  for (std::size_t k = 0; k < ref.beams.size(); ++k)
    out.beam_labels[static_cast<std::size_t>(ref.beams[k])] = out.window.labels[k];
  out.milliseconds =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  ready.push_back(std::move(out));
}

}  // namespace landscape
