#include "landscape/eval/evaluation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <unordered_map>

#include "core/line_source.h"
#include "landscape/core/error.h"
#include "landscape/core/point_index.h"
#include "landscape/core/progress.h"
#include "landscape/io/cloud_io.h"
#include "landscape/io/log_reader.h"
#include "landscape/io/scan_cloud.h"

namespace landscape {
namespace {
using Vec2 = Eigen::Vector2d;

double ratioOr(double num, double den, double empty) { return den > 0 ? num / den : empty; }

std::uint64_t key(const LabelRow& r) { return (static_cast<std::uint64_t>(r.scan) << 32) | r.beam; }
}  // namespace

// ---- labels ----------------------------------------------------------------------------------
void finishLabelMetrics(LabelMetrics& m) {
  const double tp = static_cast<double>(m.true_positive), fp = static_cast<double>(m.false_positive);
  const double fn = static_cast<double>(m.false_negative), tn = static_cast<double>(m.true_negative);
  const double n = tp + fp + fn + tn;
  m.precision = ratioOr(tp, tp + fp, fn == 0 ? 1.0 : 0.0);
  m.recall = ratioOr(tp, tp + fn, 1.0);
  m.f1 = ratioOr(2 * m.precision * m.recall, m.precision + m.recall, 0.0);
  m.iou = ratioOr(tp, tp + fp + fn, 1.0);
  m.static_accuracy = ratioOr(tn, tn + fp, 1.0);
  m.predicted_dynamic_rate = ratioOr(tp + fp, n, 0.0);
  m.true_dynamic_rate = ratioOr(tp + fn, n, 0.0);
}

LabelMetrics evaluateLabels(const std::vector<LabelRow>& predicted, const std::vector<LabelRow>& truth,
                            const std::string& predicted_path, const std::string& truth_path) {
  std::unordered_map<std::uint64_t, std::size_t> truth_index;
  truth_index.reserve(truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i)
    if (!truth_index.emplace(key(truth[i]), i).second)
      throw InputError(
          truth_path, truth[i].line,
          "duplicate row scan " + std::to_string(truth[i].scan) + " beam " + std::to_string(truth[i].beam));
  std::vector<std::uint8_t> used(truth.size(), 0);
  LabelMetrics m;
  for (const auto& p : predicted) {
    const auto it = truth_index.find(key(p));
    if (it == truth_index.end())
      throw InputError(predicted_path, p.line,
                       "row scan " + std::to_string(p.scan) + " beam " + std::to_string(p.beam) +
                           " is not in " + truth_path);
    if (used[it->second]++)
      throw InputError(predicted_path, p.line,
                       "duplicate row scan " + std::to_string(p.scan) + " beam " + std::to_string(p.beam));
    const Label t = truth[it->second].label;
    if (t == Label::Invalid) {
      ++m.excluded;
      continue;
    }
    const bool pd = p.label == Label::Dynamic, td = t == Label::Dynamic;
    if (pd && td)
      ++m.true_positive;
    else if (pd)
      ++m.false_positive;
    else if (td)
      ++m.false_negative;
    else
      ++m.true_negative;
  }
  for (std::size_t i = 0; i < truth.size(); ++i)
    if (!used[i])
      throw InputError(truth_path, truth[i].line,
                       "row scan " + std::to_string(truth[i].scan) + " beam " +
                           std::to_string(truth[i].beam) + " is missing from " + predicted_path);
  finishLabelMetrics(m);
  return m;
}

// ---- trajectories ------------------------------------------------------------------------------
Pose2D alignSE2(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  if (a.empty() || a.size() != b.size()) return {};
  Vec2 ca = Vec2::Zero(), cb = Vec2::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) {
    ca += a[i];
    cb += b[i];
  }
  ca /= static_cast<double>(a.size());
  cb /= static_cast<double>(b.size());
  // The rotation maximising sum b'_i . R a'_i: theta = atan2(sum a' x b', sum a' . b').
  double s_dot = 0, s_cross = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Vec2 p = a[i] - ca, q = b[i] - cb;
    s_dot += p.dot(q);
    s_cross += p.x() * q.y() - p.y() * q.x();
  }
  const double theta = std::atan2(s_cross, s_dot);
  const Eigen::Rotation2Dd R(theta);
  const Vec2 t = cb - R * ca;
  return {t.x(), t.y(), theta};
}

namespace {
Vec2 apply(const Pose2D& T, const Vec2& p) {
  const double c = std::cos(T.theta), s = std::sin(T.theta);
  return {T.x + c * p.x() - s * p.y(), T.y + s * p.x() + c * p.y()};
}

RelativeError relativeError(const std::vector<Pose2D>& pred, const std::vector<Pose2D>& gt, double delta) {
  RelativeError e;
  e.delta = delta;
  std::vector<double> along(gt.size(), 0.0);
  for (std::size_t i = 1; i < gt.size(); ++i)
    along[i] = along[i - 1] + std::hypot(gt[i].x - gt[i - 1].x, gt[i].y - gt[i - 1].y);
  double sum_t = 0, sum_r = 0;
  std::size_t j = 0;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    j = std::max(j, i + 1);
    while (j < gt.size() && along[j] - along[i] < delta - 1e-9) ++j;  // first pose >= delta along
    if (j >= gt.size()) break;
    // E = (G_i^-1 G_j)^-1 (P_i^-1 P_j)
    const Pose2D E = between(between(gt[i], gt[j]), between(pred[i], pred[j]));
    sum_t += E.x * E.x + E.y * E.y;
    sum_r += E.theta * E.theta;
    ++e.pairs;
  }
  if (e.pairs > 0) {
    e.translation_rmse = std::sqrt(sum_t / e.pairs);
    e.rotation_rmse_deg = std::sqrt(sum_r / e.pairs) * 180.0 / M_PI;
  }
  return e;
}
}  // namespace

TrajectoryMetrics evaluateTrajectory(const Trajectory& predicted, const Trajectory& truth, bool align,
                                     const std::vector<double>& rpe_deltas, double max_time_difference) {
  Trajectory gt_sorted = truth;
  std::stable_sort(gt_sorted.begin(), gt_sorted.end(),
                   [](const StampedPose& a, const StampedPose& b) { return a.t < b.t; });
  std::vector<Pose2D> pred, gt;
  TrajectoryMetrics m;
  for (const auto& p : predicted) {
    const auto it = std::lower_bound(gt_sorted.begin(), gt_sorted.end(), p.t,
                                     [](const StampedPose& s, double t) { return s.t < t; });
    const StampedPose* best = nullptr;
    if (it != gt_sorted.end()) best = &*it;
    if (it != gt_sorted.begin() && (best == nullptr || std::abs((it - 1)->t - p.t) < std::abs(best->t - p.t)))
      best = &*(it - 1);
    if (best == nullptr || std::abs(best->t - p.t) > max_time_difference) {
      ++m.unmatched;
      continue;
    }
    pred.push_back(p.pose);
    gt.push_back(best->pose);
  }
  m.matched = pred.size();
  if (m.matched == 0)
    throw std::invalid_argument("no predicted pose has a ground-truth pose within " +
                                std::to_string(max_time_difference) + " s");
  if (align) {
    std::vector<Vec2> a, b;
    for (std::size_t i = 0; i < pred.size(); ++i) {
      a.emplace_back(pred[i].x, pred[i].y);
      b.emplace_back(gt[i].x, gt[i].y);
    }
    m.alignment = alignSE2(a, b);
  }
  double sum = 0;
  for (std::size_t i = 0; i < pred.size(); ++i) {
    const Vec2 e = apply(m.alignment, {pred[i].x, pred[i].y}) - Vec2(gt[i].x, gt[i].y);
    sum += e.squaredNorm();
    m.ate_mean += e.norm();
    m.ate_max = std::max(m.ate_max, e.norm());
  }
  m.ate_rmse = std::sqrt(sum / m.matched);
  m.ate_mean /= static_cast<double>(m.matched);
  for (double d : rpe_deltas) m.rpe.push_back(relativeError(pred, gt, d));
  return m;
}

// ---- maps ------------------------------------------------------------------------------------
namespace {

std::vector<Vec2> occupiedCentres(const OccupancyGrid& g) {
  std::vector<Vec2> out;
  for (int r = 0; r < g.height; ++r)
    for (int c = 0; c < g.width; ++c)
      if (classify(g.at(c, r)) == CellClass::Occupied) out.push_back(g.centre(c, r));
  return out;
}

/// A distance field over a grid, looked up at world points. Outside the grid: the value of the
/// nearest border cell plus the distance to it (no source anywhere: `none`).
struct Field {
  const OccupancyGrid* grid;
  std::vector<float> d;
  float lookup(const Vec2& p, float none) const {
    const Eigen::Vector2i c = grid->cellOf(p);
    if (grid->width == 0 || grid->height == 0) return none;
    const int cc = std::clamp(c.x(), 0, grid->width - 1), cr = std::clamp(c.y(), 0, grid->height - 1);
    const float inside = d[static_cast<std::size_t>(cr) * grid->width + cc];
    if (inside >= 1e8f) return none;
    if (cc == c.x() && cr == c.y()) return inside;
    return inside + static_cast<float>((grid->centre(cc, cr) - p).norm());
  }
};

double score(const Field& f, const std::vector<Vec2>& pts, const Pose2D& T, double cap) {
  double s = 0;
  for (const auto& p : pts) s += std::min<double>(f.lookup(apply(T, p), static_cast<float>(cap)), cap);
  return s / static_cast<double>(std::max<std::size_t>(1, pts.size()));
}

std::vector<Vec2> subsample(const std::vector<Vec2>& pts, std::size_t max_count) {
  if (pts.size() <= max_count) return pts;
  std::vector<Vec2> out;
  const double step = static_cast<double>(pts.size()) / max_count;
  for (std::size_t k = 0; k < max_count; ++k) out.push_back(pts[static_cast<std::size_t>(k * step)]);
  return out;
}

/// Pattern search around T: shrink steps until they are below 1 mm / 0.01 degree.
Pose2D refine(const Field& f, const std::vector<Vec2>& pts, Pose2D T, double cap, double step_xy,
              double step_theta) {
  double best = score(f, pts, T, cap);
  while (step_xy > 1e-3 || step_theta > 1.7e-4) {
    bool improved = false;
    const Pose2D moves[6] = {{step_xy, 0, 0},  {-step_xy, 0, 0},   {0, step_xy, 0},
                             {0, -step_xy, 0}, {0, 0, step_theta}, {0, 0, -step_theta}};
    for (const auto& d : moves) {
      const Pose2D c{T.x + d.x, T.y + d.y, T.theta + d.theta};
      const double s = score(f, pts, c, cap);
      if (s < best - 1e-12) {
        best = s;
        T = c;
        improved = true;
      }
    }
    if (!improved) {
      step_xy *= 0.5;
      step_theta *= 0.5;
    }
  }
  return T;
}

/// Coarse exhaustive search over yaw and shift, then refinement of the best candidates.
Pose2D searchAlignment(const Field& ref_field, const OccupancyGrid& ref,
                       const std::vector<Vec2>& pred_walls) {
  if (pred_walls.empty()) return {};
  const auto coarse_pts = subsample(pred_walls, 200);
  const auto fine_pts = subsample(pred_walls, 2000);
  Vec2 centroid = Vec2::Zero();
  for (const auto& p : coarse_pts) centroid += p;
  centroid /= static_cast<double>(coarse_pts.size());
  const auto ref_walls = occupiedCentres(ref);
  Vec2 lo = ref_walls.empty() ? ref.origin : ref_walls.front(), hi = lo;
  for (const auto& p : ref_walls) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  struct Candidate {
    double score;
    Pose2D T;
  };
  std::vector<Candidate> best;
  const double step_xy = 0.5, step_theta = 3.0 * M_PI / 180.0, coarse_cap = 1.0;
  for (double theta = 0; theta < 2 * M_PI - 1e-9; theta += step_theta) {
    const Eigen::Rotation2Dd R(theta);
    const Vec2 rc = R * centroid;
    for (double x = lo.x(); x <= hi.x(); x += step_xy) {
      for (double y = lo.y(); y <= hi.y(); y += step_xy) {
        const Pose2D T{x - rc.x(), y - rc.y(), theta};  // puts the centroid at (x, y)
        const double s = score(ref_field, coarse_pts, T, coarse_cap);
        if (best.size() < 8 || s < best.back().score) {
          best.push_back({s, T});
          std::sort(best.begin(), best.end(),
                    [](const Candidate& a, const Candidate& b) { return a.score < b.score; });
          if (best.size() > 8) best.pop_back();
        }
      }
    }
  }
  Pose2D winner;
  double winner_score = std::numeric_limits<double>::max();
  for (const auto& c : best) {
    const Pose2D T = refine(ref_field, fine_pts, c.T, 0.5, step_xy / 2, step_theta / 2);
    const double s = score(ref_field, fine_pts, T, 0.5);
    if (s < winner_score) {
      winner_score = s;
      winner = T;
    }
  }
  return {winner.x, winner.y, normalizeAngle(winner.theta)};
}

}  // namespace

MapMetrics evaluateMap(const OccupancyGrid& predicted, const OccupancyGrid& reference, double tolerance,
                       bool search_alignment) {
  const auto is_occupied = [](float v) { return classify(v) == CellClass::Occupied; };
  const auto is_known = [](float v) { return v >= 0.0f; };
  const Field ref_walls{&reference, distanceTransform(reference, is_occupied)};
  const Field pred_walls{&predicted, distanceTransform(predicted, is_occupied)};
  const Field pred_known{&predicted, distanceTransform(predicted, is_known)};
  const auto pred_cells = occupiedCentres(predicted);
  MapMetrics m;
  if (search_alignment) m.alignment = searchAlignment(ref_walls, reference, pred_cells);
  m.alignment_score = score(ref_walls, subsample(pred_cells, 2000), m.alignment, 0.5);
  const float tol = static_cast<float>(tolerance);
  const float far = std::numeric_limits<float>::max();
  m.predicted_occupied = pred_cells.size();
  for (const auto& p : pred_cells) {
    const Vec2 q = apply(m.alignment, p);
    const bool near_wall = ref_walls.lookup(q, far) <= tol;
    m.matched_predicted += near_wall;
    const Eigen::Vector2i c = reference.cellOf(q);
    const bool ref_free =
        reference.inside(c.x(), c.y()) && classify(reference.at(c.x(), c.y())) == CellClass::Free;
    m.ghosts += (!near_wall && ref_free);
  }
  const Pose2D inv = inverse(m.alignment);
  for (const auto& r : occupiedCentres(reference)) {
    ++m.reference_occupied;
    const Vec2 p = apply(inv, r);
    if (pred_known.lookup(p, far) > tol) continue;  // never observed by the prediction
    ++m.observed_reference;
    m.matched_reference += pred_walls.lookup(p, far) <= tol;
  }
  m.precision =
      ratioOr(static_cast<double>(m.matched_predicted), static_cast<double>(m.predicted_occupied), 0.0);
  m.recall =
      ratioOr(static_cast<double>(m.matched_reference), static_cast<double>(m.observed_reference), 0.0);
  m.ghost_fraction = ratioOr(static_cast<double>(m.ghosts), static_cast<double>(m.predicted_occupied), 0.0);
  return m;
}

// ---- revisit fit -------------------------------------------------------------------------------
namespace {
bool isRevisit(const std::vector<std::vector<Pose2D>>& poses, std::size_t i, std::size_t j,
               const RevisitFitParams& s) {
  for (const auto& trajectory : poses) {
    const Pose2D d = between(trajectory[i], trajectory[j]);
    if (std::hypot(d.x, d.y) > s.distance || std::abs(d.theta) > s.yaw) return false;
  }
  return true;
}

/// Point-to-line distance of `p` to the line through `a` and `b`, |(p - a) x (b - a)| / |b - a|;
/// the distance to `a` when b is not on a's surface.
double pointToLine(const Eigen::Vector2f& p, const Eigen::Vector2f& a, const Eigen::Vector2f& b,
                   double max_gap) {
  const Eigen::Vector2f e = b - a, q = p - a;
  const float length = e.norm();
  if (length < 1e-6f || length > max_gap) return q.norm();
  return std::abs(q.x() * e.y() - q.y() * e.x()) / length;
}

/// Mean of the smallest `kept_fraction` of scan j's truncated point-to-line distances to scan i
/// (RevisitFitParams), scan j placed into i's frame by `i_from_j`.
double revisitScore(const IndexedScan& target, const std::vector<Eigen::Vector2f>& source,
                    const Pose2D& i_from_j, const RevisitFitParams& s, std::vector<double>& distances,
                    std::vector<int>& nearest) {
  distances.clear();
  const double c = std::cos(i_from_j.theta), sn = std::sin(i_from_j.theta);
  const auto& points = target.sensorPoints();
  for (const Eigen::Vector2f& q : source) {
    const Eigen::Vector2f p(static_cast<float>(i_from_j.x + c * q.x() - sn * q.y()),
                            static_cast<float>(i_from_j.y + sn * q.x() + c * q.y()));
    target.nearestK(Eigen::Vector3f(p.x(), p.y(), 0.0f), 2, nearest);
    double d = s.cap;
    if (nearest.size() == 2)
      d = pointToLine(p, points[nearest[0]].head<2>(), points[nearest[1]].head<2>(), s.max_gap);
    else if (nearest.size() == 1)
      d = (p - points[nearest[0]].head<2>()).norm();
    distances.push_back(std::min(d, s.cap));
  }
  if (distances.empty()) return s.cap;
  const std::size_t kept = std::max<std::size_t>(
      1, static_cast<std::size_t>(s.kept_fraction * static_cast<double>(distances.size())));
  std::nth_element(distances.begin(), distances.begin() + static_cast<std::ptrdiff_t>(kept - 1),
                   distances.end());
  double sum = 0.0;
  for (std::size_t k = 0; k < kept; ++k) sum += distances[k];
  return sum / static_cast<double>(kept);
}
}  // namespace

RevisitFit evaluateRevisitFit(const std::vector<std::vector<Eigen::Vector2f>>& scans,
                              const std::vector<std::vector<Pose2D>>& sensor_poses,
                              const RevisitFitParams& settings) {
  for (const auto& trajectory : sensor_poses)
    if (trajectory.size() != scans.size())
      throw std::invalid_argument("evaluateRevisitFit: one pose per scan in every trajectory");
  std::vector<std::pair<std::size_t, std::size_t>> candidates;
  for (std::size_t i = 0; i < scans.size(); ++i)
    for (std::size_t j = i + settings.min_separation; j < scans.size(); ++j)
      if (!scans[i].empty() && !scans[j].empty() && isRevisit(sensor_poses, i, j, settings))
        candidates.emplace_back(i, j);
  const std::size_t stride = std::max<std::size_t>(
      1, (candidates.size() + settings.max_pairs - 1) / std::max<std::size_t>(1, settings.max_pairs));
  RevisitFit fit;
  fit.residual.assign(sensor_poses.size(), 0.0);
  fit.best.assign(sensor_poses.size(), 0);
  std::unique_ptr<IndexedScan> target;
  std::size_t target_scan = scans.size();
  std::vector<double> distances, scores(sensor_poses.size());
  std::vector<int> nearest;
  for (std::size_t c = 0; c < candidates.size(); c += stride) {
    const auto [i, j] = candidates[c];
    if (i != target_scan) {  // candidates are ordered by i: one KD-tree per target scan
      std::vector<Eigen::Vector3f> points;
      for (const Eigen::Vector2f& p : scans[i]) points.emplace_back(p.x(), p.y(), 0.0f);
      target = std::make_unique<IndexedScan>(std::move(points), Eigen::Isometry3d::Identity());
      target_scan = i;
    }
    for (std::size_t k = 0; k < sensor_poses.size(); ++k) {
      scores[k] = revisitScore(*target, scans[j], between(sensor_poses[k][i], sensor_poses[k][j]), settings,
                               distances, nearest);
      fit.residual[k] += scores[k];
    }
    ++fit.best[static_cast<std::size_t>(std::min_element(scores.begin(), scores.end()) - scores.begin())];
    ++fit.pairs;
  }
  for (double& r : fit.residual) r = fit.pairs ? r / static_cast<double>(fit.pairs) : 0.0;
  return fit;
}

DynamicMapMetrics evaluateDynamicMap(const std::vector<Eigen::Vector3f>& output,
                                     const std::vector<Eigen::Vector3f>& truth,
                                     const std::vector<bool>& truth_dynamic, double distance) {
  if (truth.size() != truth_dynamic.size())
    throw std::invalid_argument("evaluateDynamicMap: one label per ground-truth point");
  DynamicMapMetrics m;
  m.output_points = output.size();
  const IndexedScan index(output, Eigen::Isometry3d::Identity());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const bool kept = !output.empty() && index.nearest(truth[i], static_cast<float>(distance)) >= 0;
    if (truth_dynamic[i]) {
      ++m.dynamic_points;
      m.removed_dynamic += kept ? 0 : 1;
    } else {
      ++m.static_points;
      m.kept_static += kept ? 1 : 0;
    }
  }
  // 0 / 0 is no score: a ground truth without dynamic points says nothing of DA (issue #21: it
  // scored DA 100, and an empty ground truth AA 100)
  const double undefined = std::numeric_limits<double>::quiet_NaN();
  m.sa = m.static_points ? 100.0 * static_cast<double>(m.kept_static) / static_cast<double>(m.static_points)
                         : undefined;
  m.da = m.dynamic_points
             ? 100.0 * static_cast<double>(m.removed_dynamic) / static_cast<double>(m.dynamic_points)
             : undefined;
  m.aa = std::sqrt(m.sa * m.da);
  m.ha = m.sa + m.da > 0 ? 2.0 * m.sa * m.da / (m.sa + m.da) : (m.sa + m.da == 0 ? 0.0 : undefined);
  return m;
}

// ---- relations (Kuemmerle et al. 2009) --------------------------------------------------------
std::vector<Relation> readRelations(const std::string& path) {
  LineSource source(path);
  std::vector<std::string_view> fields;
  std::string_view line;
  std::vector<Relation> relations;
  while (source.next(line)) {
    splitFields(line, fields);
    if (fields.empty() || fields[0][0] == '#') continue;
    if (fields.size() != 8)
      throw InputError(path, source.lineNumber(),
                       "relation has " + std::to_string(fields.size()) +
                           " fields, expected 8 (t1 t2 x y z roll pitch yaw)");
    double v[8];
    for (int i = 0; i < 8; ++i)
      v[i] = parseNumber(fields[static_cast<std::size_t>(i)], source, "relation value");
    if (v[4] != 0.0 || v[5] != 0.0 || v[6] != 0.0)
      throw InputError(path, source.lineNumber(), "relation is not planar (z, roll and pitch must be 0)");
    if (std::abs(v[2]) > 1e6 || std::abs(v[3]) > 1e6 || std::abs(v[7]) > 1e3)
      throw InputError(path, source.lineNumber(), "relation motion out of range");
    relations.push_back({v[0], v[1], {v[2], v[3], v[7]}, source.lineNumber()});
  }
  return relations;
}

namespace {

/// Index of the pose whose stamp is nearest t within tolerance, or -1.
long nearestStamp(const std::vector<std::pair<double, std::size_t>>& sorted, double t, double tolerance) {
  const auto it =
      std::lower_bound(sorted.begin(), sorted.end(), std::make_pair(t - tolerance, std::size_t{0}));
  long best = -1;
  double best_dt = tolerance;
  for (auto j = it; j != sorted.end() && j->first <= t + tolerance; ++j) {
    const double dt = std::abs(j->first - t);
    if (dt <= best_dt) {
      best_dt = dt;
      best = static_cast<long>(j->second);
    }
  }
  return best;
}

ErrorStatistics statistics(const std::vector<double>& v) {
  ErrorStatistics s;
  if (v.empty()) return s;
  double sum = 0.0;
  for (double a : v) {
    sum += a;
    s.max = std::max(s.max, a);
  }
  s.mean = sum / static_cast<double>(v.size());
  double sq = 0.0;
  for (double a : v) sq += (a - s.mean) * (a - s.mean);
  s.std = std::sqrt(sq / static_cast<double>(v.size()));
  return s;
}

}  // namespace

RelationMetrics evaluateRelations(const Trajectory& trajectory, const std::vector<Relation>& relations,
                                  double max_time_difference) {
  std::vector<std::pair<double, std::size_t>> sorted;
  sorted.reserve(trajectory.size());
  for (std::size_t i = 0; i < trajectory.size(); ++i) sorted.emplace_back(trajectory[i].t, i);
  std::sort(sorted.begin(), sorted.end());
  RelationMetrics m;
  std::vector<double> translation, rotation, translation_sq, rotation_sq;
  for (const Relation& r : relations) {
    const long a = nearestStamp(sorted, r.t1, max_time_difference);
    const long b = nearestStamp(sorted, r.t2, max_time_difference);
    if (a < 0 || b < 0) {
      ++m.unmatched;
      m.unmatched_lines.push_back(r.line);
      continue;
    }
    ++m.matched;
    // d = x(t1)^-1 (+) x(t2);  e = d*^-1 (+) d
    const Pose2D d =
        between(trajectory[static_cast<std::size_t>(a)].pose, trajectory[static_cast<std::size_t>(b)].pose);
    const Pose2D e = between(r.motion, d);
    const double t = std::hypot(e.x, e.y);
    const double yaw = std::abs(std::remainder(e.theta, 2.0 * M_PI)) * 180.0 / M_PI;
    translation.push_back(t);
    rotation.push_back(yaw);
    translation_sq.push_back(t * t);
    rotation_sq.push_back(yaw * yaw);
  }
  if (m.matched == 0)
    throw std::invalid_argument("no relation matches the trajectory's stamps (within " +
                                std::to_string(max_time_difference) + " s)");
  m.translation = statistics(translation);
  m.rotation_deg = statistics(rotation);
  m.translation_squared = statistics(translation_sq);
  m.rotation_squared_deg = statistics(rotation_sq);
  return m;
}

DynamicMapMetrics evaluateDynamicMapFiles(const std::string& output_path, const std::string& truth_path,
                                          double distance) {
  const Cloud output = loadCloud(output_path);
  bool has_intensity = false;
  const Cloud truth = loadCloud(truth_path, Format::Auto, &has_intensity);
  if (!has_intensity)
    throw InputError(truth_path, 0, "the ground-truth map has no intensity field (1 marks a dynamic point)");
  std::vector<Eigen::Vector3f> out, gt;
  std::vector<bool> dynamic;
  out.reserve(output.size());
  for (const auto& p : output) out.emplace_back(p.x, p.y, p.z);
  if (truth.empty()) throw InputError(truth_path, 0, "the ground-truth map has no points");
  gt.reserve(truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const auto& p = truth[i];
    if (!std::isfinite(p.intensity))
      throw InputError(truth_path, 0,
                       "point " + std::to_string(i) + ": its label (intensity) is not a number");
    gt.emplace_back(p.x, p.y, p.z);
    dynamic.push_back(p.intensity > 0.5f);
  }
  return evaluateDynamicMap(out, gt, dynamic, distance);
}

RevisitFit evaluateRevisitFitOnLog(const std::string& log_path, Format format, const BagTopics& topics,
                                   const std::vector<std::string>& trajectory_paths,
                                   const RevisitFitParams& params) {
  std::vector<std::vector<Eigen::Vector2f>> scans;
  std::vector<std::vector<Pose2D>> sensor_poses;
  std::vector<Trajectory> trajectories;
  for (const std::string& path : trajectory_paths) trajectories.push_back(readTum(path));
  sensor_poses.assign(trajectories.size(), {});
  auto log = openLog(log_path, format, topics);
  std::vector<ScanPoses> lookups(trajectories.begin(), trajectories.end());
  Scan scan;
  Progress progress("eval revisit-fit: scan");
  while (log->next(scan)) {
    const std::size_t n = scans.size();
    const Pose2D mounting = between(scan.odometry, scan.sensor);
    for (std::size_t k = 0; k < trajectories.size(); ++k) {
      checkPosesPerScan(trajectory_paths[k], trajectories[k].size(), n + 1, false);
      const Pose2D* pose = lookups[k].find(n, scan.timestamp);
      if (!pose)
        throw InputError(trajectory_paths[k], 0,
                         "no pose for scan " + std::to_string(n) + " (each pose serves one scan)");
      sensor_poses[k].push_back(compose(*pose, mounting));
    }
    const auto& directions = beamDirections(scan);
    std::vector<Eigen::Vector2f> points;
    for (std::size_t b = 0; b < scan.size(); ++b)
      if (scan.hasReturn(b)) points.push_back(scan.ranges[b] * directions[b]);
    scans.push_back(std::move(points));
    progress.update(scans.size());
  }
  progress.finish();
  for (std::size_t k = 0; k < trajectories.size(); ++k)
    checkPosesPerScan(trajectory_paths[k], trajectories[k].size(), scans.size(), true);
  return evaluateRevisitFit(scans, sensor_poses, params);
}

}  // namespace landscape
