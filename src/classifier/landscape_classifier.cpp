// The landscape classifier: tracks across a window, propensities, the signed graph, its solvers,
// and the labelling rules (METHOD.md sections 3-5).
#include "landscape/classifier/landscape_classifier.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <stdexcept>

#include "core/name_table.h"

namespace landscape {

// ---- names -----------------------------------------------------------------------------------
namespace {
const NameTable<Propensity> kPropensities = {{Propensity::Rigidity, "rigidity"},
                                             {Propensity::Hua2016, "hua2016"}};
const NameTable<Energy> kEnergies = {{Energy::AxelrodBennett, "axelrod-bennett"}, {Energy::Eq12, "eq12"}};
const NameTable<Solver> kSolvers = {
    {Solver::Descent, "descent"}, {Solver::Spectral, "spectral"}, {Solver::Exact, "exact"}};
}  // namespace

std::string propensityName(Propensity p) { return nameIn(kPropensities, p, "?"); }
std::string energyName(Energy e) { return nameIn(kEnergies, e, "?"); }
std::string solverName(Solver s) { return nameIn(kSolvers, s, "?"); }
std::vector<std::string> propensityNames() { return namesIn(kPropensities); }
std::vector<std::string> energyNames() { return namesIn(kEnergies); }
std::vector<std::string> solverNames() { return namesIn(kSolvers); }
std::string evidenceName(Evidence e) {
  switch (e) {
    case Evidence::Graph:
      return "graph";
    case Evidence::PartialTrack:
      return "partial-track";
    case Evidence::SeeThrough:
      return "see-through";
    case Evidence::Displacement:
      return "displacement";
    case Evidence::Object:
      return "object";
    case Evidence::Neighbours:
      return "neighbours";
    case Evidence::Ground:
      return "ground";
    case Evidence::GroundContact:
      return "ground-contact";
    case Evidence::None:
      return "none";
  }
  return "?";
}

Propensity parsePropensity(const std::string& n) { return valueListed(kPropensities, n, "propensity"); }
Energy parseEnergy(const std::string& n) { return valueListed(kEnergies, n, "energy"); }
Solver parseSolver(const std::string& n) { return valueListed(kSolvers, n, "solver"); }

// ---- the graph and its solvers -----------------------------------------------------------------
float SignedGraph::weight(std::size_t i, std::size_t j) const { return weights[i * n + j]; }

double cutEnergy(const SignedGraph& g, const std::vector<std::uint8_t>& x) {
  double e = 0.0;
  for (std::size_t i = 0; i < g.n; ++i)
    g.forEachNeighbour(i, [&](int j, float w) {
      if (static_cast<std::size_t>(j) > i && x[i] != x[static_cast<std::size_t>(j)]) e += w;
    });
  return e;
}

void descend(const SignedGraph& g, std::vector<std::uint8_t>& x, bool keep_both_groups) {
  // g_k = sum_{same side} w_kj - sum_{other side} w_kj: flipping k changes E by exactly g_k.
  std::vector<double> gain(g.n, 0.0);
  std::size_t ones = 0;
  for (std::size_t k = 0; k < g.n; ++k) {
    ones += x[k];
    g.forEachNeighbour(k,
                       [&](int j, float w) { gain[k] += x[static_cast<std::size_t>(j)] == x[k] ? w : -w; });
  }
  const double eps = 1e-9;
  for (int sweep = 0; sweep < 1000; ++sweep) {
    bool flipped = false;
    for (std::size_t k = 0; k < g.n; ++k) {
      if (gain[k] >= -eps) continue;
      const std::size_t group_size = x[k] ? ones : g.n - ones;
      if (keep_both_groups && group_size <= 1) continue;
      x[k] ^= 1;
      ones = x[k] ? ones + 1 : ones - 1;
      gain[k] = -gain[k];
      // O(degree) update: j on k's new side gains +2w, on its old side -2w.
      g.forEachNeighbour(k, [&](int j, float w) {
        const auto uj = static_cast<std::size_t>(j);
        gain[uj] += x[uj] == x[k] ? 2.0 * w : -2.0 * w;
      });
      flipped = true;
    }
    if (!flipped) break;
  }
}

std::vector<double> leadingEigenvector(const SignedGraph& g, int iterations) {
  std::vector<double> v(g.n, 1.0 / std::sqrt(static_cast<double>(std::max<std::size_t>(1, g.n)))), next(g.n);
  for (int it = 0; it < iterations; ++it) {
    std::fill(next.begin(), next.end(), 0.0);
    for (std::size_t i = 0; i < g.n; ++i) {
      double s = v[i] * 1e-3;  // a small self-loop keeps the iteration from oscillating
      g.forEachNeighbour(i, [&](int j, float w) {
        if (w > 0.0f) s += w * v[static_cast<std::size_t>(j)];
      });
      next[i] = s;
    }
    double norm = 0.0;
    for (double a : next) norm += a * a;
    norm = std::sqrt(norm);
    if (norm < 1e-300) break;
    double change = 0.0;
    for (std::size_t i = 0; i < g.n; ++i) {
      const double a = next[i] / norm;
      change += std::abs(a - v[i]);
      v[i] = a;
    }
    if (change < 1e-9 * static_cast<double>(g.n)) break;
  }
  return v;
}

std::vector<std::uint8_t> exactMinimum(const SignedGraph& g, bool keep_both_groups) {
  if (g.n > kExactSolverLimit)
    throw std::invalid_argument("the exact solver takes at most " + std::to_string(kExactSolverLimit) +
                                " nodes");
  std::vector<std::uint8_t> x(g.n, 0), best(g.n, 0);
  if (g.n == 0) return best;
  double best_energy = std::numeric_limits<double>::infinity();
  // Node 0 stays in group 0 (the energy is symmetric under swapping the groups).
  const std::uint64_t count = 1ull << (g.n - 1);
  for (std::uint64_t mask = 0; mask < count; ++mask) {
    if (keep_both_groups && mask == 0) continue;
    for (std::size_t i = 1; i < g.n; ++i) x[i] = (mask >> (i - 1)) & 1u;
    const double e = cutEnergy(g, x);
    if (e < best_energy - 1e-12) {
      best_energy = e;
      best = x;
    }
  }
  return best;
}

namespace {

// ---- tracks ------------------------------------------------------------------------------------
/// Correspondences of the reference points across the window (nearest neighbour in the
/// odometry frame within the gate, METHOD.md 3.1), and what the propensities need of them.
struct Tracks {
  std::size_t scans = 0;                      // t, the window size
  std::vector<int> points;                    // reference point of each track
  std::vector<Eigen::Vector3f> q0, l0;        // reference position: sensor frame, odometry frame
  std::vector<Eigen::Vector3f> q, l;          // [a * P + k]: scan a's corresponding point
  std::vector<std::uint8_t> valid;            // [a * P + k]
  std::vector<float> spacing;                 // [a * P + k]: sampling distance around the correspondence
  std::vector<char> surface_spacing;          // [a]: window scan a's spacing follows its surfaces (2D beams)
  std::vector<Eigen::Isometry3f> correction;  // [a]: reference odometry frame -> where scan a sees it
  std::vector<int> length;                    // correspondences of track k
  std::vector<int> visible;                   // scans in which k's place is in view and not occluded
  std::vector<int> see_through;               // scans whose beam passes through k's place: it moved away
  std::size_t size() const { return points.size(); }
  /// Evidence of motion from free space: the place was seen through in enough scans.
  bool seenThrough(std::size_t k) const {
    return see_through[k] >= 2 && 10 * see_through[k] >= 3 * (visible[k] + see_through[k]);
  }
  bool has(std::size_t a, std::size_t k) const { return valid[a * size() + k] != 0; }
};

/// Least-squares rigid transform mapping src onto dst (Umeyama, no scale); planar data (z = 0)
/// gets the closed-form 2D solution, so it can never mirror the plane.
Eigen::Isometry3f rigidFit(const std::vector<Eigen::Vector3f>& src, const std::vector<Eigen::Vector3f>& dst) {
  Eigen::Isometry3f T = Eigen::Isometry3f::Identity();
  if (src.size() < 3) return T;
  bool planar = true;
  for (std::size_t i = 0; i < src.size() && planar; ++i) planar = src[i].z() == 0.0f && dst[i].z() == 0.0f;
  Eigen::Vector3d cs = Eigen::Vector3d::Zero(), cd = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < src.size(); ++i) {
    cs += src[i].cast<double>();
    cd += dst[i].cast<double>();
  }
  cs /= static_cast<double>(src.size());
  cd /= static_cast<double>(src.size());
  if (planar) {
    double dot = 0.0, cross = 0.0;  // theta = atan2(sum a x b, sum a . b)
    for (std::size_t i = 0; i < src.size(); ++i) {
      const Eigen::Vector3d a = src[i].cast<double>() - cs, b = dst[i].cast<double>() - cd;
      dot += a.x() * b.x() + a.y() * b.y();
      cross += a.x() * b.y() - a.y() * b.x();
    }
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(std::atan2(cross, dot), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.linear() = R.cast<float>();
    T.translation() = (cd - R * cs).cast<float>();
    return T;
  }
  Eigen::Matrix3Xd a(3, src.size()), b(3, src.size());
  for (std::size_t i = 0; i < src.size(); ++i) {
    a.col(static_cast<Eigen::Index>(i)) = src[i].cast<double>();
    b.col(static_cast<Eigen::Index>(i)) = dst[i].cast<double>();
  }
  T.matrix() = Eigen::umeyama(a, b, false).cast<float>();
  return T;
}

/// At most this many reference points (evenly strided) align the reference to a window scan: six
/// degrees of freedom from the 1e4 voxel nodes of a 3D frame need no more, and the alignment's
/// nearest-point queries (three per point and window scan) were most of a 3D frame's queries.
/// 2D scans (a few hundred points) use every point.
constexpr std::size_t kAlignmentPoints = 2048;

/// The window alignment also starts from the scans' matched poses where they differ from the
/// odometry's, and keeps that start when it explains at least this much more of the reference
/// (share of its points within 2 consistency_floor): where both fit, the odometry is the better
/// local estimate (the simulated scenes); where it is wrong (fr079 at full rate, whose wheels
/// report some runs backwards), it explains far less.
constexpr double kMatchedStartMargin = 0.05;

/// Corrects the odometry between the reference and a window scan by a few trimmed ICP steps:
/// the returned transform maps reference points (odometry frame) to where the window scan sees
/// them, so correspondences depend on the odometry only as a starting point.
Eigen::Isometry3f alignToWindowScan(const std::vector<Eigen::Vector3f>& reference, const IndexedScan& scan,
                                    float gate, float inlier_distance, double* inlier_share,
                                    const Eigen::Isometry3f& start = Eigen::Isometry3f::Identity()) {
  Eigen::Isometry3f C = start;
  std::vector<std::pair<float, std::size_t>> residual;
  std::vector<int> match(reference.size());
  const std::size_t stride = (reference.size() + kAlignmentPoints - 1) / kAlignmentPoints;
  for (int iteration = 0; iteration < 3; ++iteration) {
    residual.clear();
    int last = -1;  // the last point's match: the reference's points come in beam order
    for (std::size_t k = 0; k < reference.size(); k += stride) {
      const Eigen::Vector3f p = C * reference[k];
      match[k] = scan.nearest(p, gate, last);
      if (match[k] < 0) continue;
      last = match[k];
      residual.push_back({(scan.odometryPoints()[static_cast<std::size_t>(match[k])] - p).norm(), k});
    }
    if (residual.size() < 10) break;
    std::sort(residual.begin(), residual.end());
    residual.resize(residual.size() * 7 / 10);  // the best 70 %: the static structure
    std::vector<Eigen::Vector3f> src, dst;
    for (const auto& [r, k] : residual) {
      src.push_back(reference[k]);
      dst.push_back(scan.odometryPoints()[static_cast<std::size_t>(match[k])]);
    }
    C = rigidFit(src, dst);
  }
  if (inlier_share) {
    // how much of the reference the aligned window scan explains (the static structure both see)
    std::size_t in = 0, n = 0;
    const std::vector<Eigen::Vector3f>& points = scan.odometryPoints();
    int last = -1;
    for (std::size_t k = 0; k < reference.size(); k += stride, ++n) {
      const Eigen::Vector3f p = C * reference[k];
      // the last point's neighbour near enough answers without a search
      if (last >= 0 &&
          (points[static_cast<std::size_t>(last)] - p).squaredNorm() <= inlier_distance * inlier_distance) {
        ++in;
        continue;
      }
      const int j = scan.nearest(p, inlier_distance, last);
      if (j >= 0) {
        ++in;
        last = j;
      }
    }
    *inlier_share = n ? static_cast<double>(in) / static_cast<double>(n) : 0.0;
  }
  return C;
}

enum class Sight { Visible, Hidden, SeeThrough };

/// The visibility tolerance of a point at range r seen from `offset` scans away: the range noise,
/// the sampling of the beams at grazing incidence, and the odometry error.
float sightTolerance(float r, int offset, const ClassifierParams& p) {
  return static_cast<float>(p.consistency_floor + 2.0 * r * p.angular_resolution +
                            std::abs(offset) * (p.odometry_translation + r * p.odometry_rotation));
}

/// The beams either side of a point's bearing that its place may fall on in a scan `offset` scans
/// away: its sideways uncertainty e = consistency_floor + see_through_spread |offset|
/// (odometry_translation + r odometry_rotation) over the beam spacing r * increment, at least one.
long sightSpread(float r, int offset, float increment, const ClassifierParams& p) {
  const double lateral = p.consistency_floor + p.see_through_spread * std::abs(offset) *
                                                   (p.odometry_translation + r * p.odometry_rotation);
  return std::max(1L, static_cast<long>(std::ceil(lateral / (static_cast<double>(r) * increment))));
}

/// Where a point of the odometry frame falls in another scan: outside its field of view or behind
/// something (Hidden: no evidence either way), on its beam's return or a neighbour's (Visible), or
/// short of the returns of its beam and both neighbours with no beam within sightSpread returning
/// at its range (SeeThrough: the place is free now); else Hidden. Scans without beam geometry see
/// everything.
Sight sightOfPlanar(const IndexedScan::Beams& beams, const Eigen::Vector3f& q, int offset,
                    const ClassifierParams& p, float sampling) {
  const float r = std::hypot(q.x(), q.y());
  const float angle = std::atan2(q.y(), q.x());
  const long b = std::lround((angle - beams.angle_min) / beams.angle_increment);
  const long n = static_cast<long>(beams.ranges.size());
  if (b < 0 || b >= n) return Sight::Hidden;
  // a surface sampled more sparsely than the grazing allowance (edge-on): another scan's beam
  // through the point's place meets it up to one sample gap farther
  const float grazing = std::max(0.0f, sampling - 2.0f * r * static_cast<float>(p.angular_resolution));
  const float tolerance = sightTolerance(r, offset, p) + grazing;
  const float rho = beams.ranges[static_cast<std::size_t>(b)];
  if (rho < r - tolerance) return Sight::Hidden;  // occluded
  for (long c = std::max(0L, b - 1); c <= std::min(n - 1, b + 1); ++c)
    if (beams.ranges[static_cast<std::size_t>(c)] <= r + tolerance) return Sight::Visible;
  // Free space only where no beam the place can fall on, given how far sideways the window scan's
  // alignment may be off (sightSpread), returns at the place's range: a thin object (a chair leg)
  // that the alignment error moves off its central beams is no evidence of motion, only of not
  // knowing. A beam that stops short (an occluder in front, the next person of a crowd) says
  // nothing either way.
  const long spread = sightSpread(r, offset, std::abs(beams.angle_increment), p);
  if (b - spread < 0 || b + spread >= n) return Sight::Hidden;
  for (long c = b - spread; c <= b + spread; ++c)
    if (std::abs(beams.ranges[static_cast<std::size_t>(c)] - r) <= tolerance) return Sight::Hidden;
  return Sight::SeeThrough;
}

/// The same test in a 3D range image: the point's pixel and its 8 neighbours (azimuth wraps round
/// when the image spans 360 degrees) must all return beyond it for SeeThrough.
Sight sightOfImage(const IndexedScan::Beams& beams, const Eigen::Vector3f& q, int offset,
                   const ClassifierParams& p) {
  const float r = q.norm();
  const long columns = static_cast<long>(beams.columns()), rows = static_cast<long>(beams.rows);
  const bool wraps = static_cast<float>(columns) * std::abs(beams.angle_increment) >=
                     2.0f * static_cast<float>(M_PI) - 1e-3f;
  long col = std::lround((std::atan2(q.y(), q.x()) - beams.angle_min) / beams.angle_increment);
  if (wraps) col = ((col % columns) + columns) % columns;
  const long row = std::lround((std::atan2(q.z(), std::hypot(q.x(), q.y())) - beams.elevation_min) /
                               beams.elevation_increment);
  if (col < 0 || col >= columns || row < 0 || row >= rows) return Sight::Hidden;
  const float tolerance = sightTolerance(r, offset, p);
  auto range = [&](long rr, long cc) { return beams.ranges[static_cast<std::size_t>(rr * columns + cc)]; };
  if (range(row, col) < r - tolerance) return Sight::Hidden;  // occluded
  for (long rr = std::max(0L, row - 1); rr <= std::min(rows - 1, row + 1); ++rr)
    for (long dc = -1; dc <= 1; ++dc) {
      long cc = col + dc;
      if (wraps)
        cc = (cc + columns) % columns;
      else if (cc < 0 || cc >= columns)
        continue;
      if (range(rr, cc) <= r + tolerance) return Sight::Visible;
    }
  return Sight::SeeThrough;
}

/// `point` in the window scan's odometry frame (already corrected by alignToWindowScan),
/// `sensor_from_odometry` the inverse of the scan's pose; `sampling`: the point's surface spacing
/// in its own scan (0 when unknown).
Sight sightOf(const IndexedScan& scan, const Eigen::Isometry3f& sensor_from_odometry,
              const Eigen::Vector3f& point, int offset, const ClassifierParams& p, float sampling) {
  if (!scan.hasBeams()) return Sight::Visible;
  const Eigen::Vector3f q = sensor_from_odometry * point;
  return scan.beams().rows > 1 ? sightOfImage(scan.beams(), q, offset, p)
                               : sightOfPlanar(scan.beams(), q, offset, p, sampling);
}

Tracks findTracks(const IndexedScan& reference, const std::vector<const IndexedScan*>& window,
                  const std::vector<int>& offsets, const std::vector<Eigen::Isometry3f>& corrections,
                  const ClassifierParams& params, const std::vector<int>& query) {
  Tracks t;
  t.scans = window.size();
  if (query.empty()) {
    t.points.resize(reference.size());
    std::iota(t.points.begin(), t.points.end(), 0);
  } else {
    t.points = query;
  }
  const std::size_t P = t.points.size();
  t.q0.resize(P);
  t.l0.resize(P);
  t.q.resize(t.scans * P);
  t.l.resize(t.scans * P);
  t.valid.assign(t.scans * P, 0);
  t.spacing.assign(t.scans * P, 0.0f);
  t.surface_spacing.resize(t.scans);
  for (std::size_t a = 0; a < t.scans; ++a) t.surface_spacing[a] = window[a]->surfaceSpacing() ? 1 : 0;
  t.length.assign(P, 0);
  t.visible.assign(P, 0);
  t.see_through.assign(P, 0);
  const auto gate = static_cast<float>(params.gate_radius);
  for (std::size_t k = 0; k < P; ++k) {
    const auto i = static_cast<std::size_t>(t.points[k]);
    t.q0[k] = reference.sensorPoints()[i];
    t.l0[k] = reference.odometryPoints()[i];
  }
  t.correction = corrections;
  const auto& correction = t.correction;
  std::vector<float> sampling(P, 0.0f);
  if (reference.surfaceSpacing())
    for (std::size_t k = 0; k < P; ++k)
      sampling[k] = reference.spacing()[static_cast<std::size_t>(t.points[k])];
  // one window scan at a time, every point against it: its KD-tree and range image stay in the
  // cache (24 frames' of them do not)
  for (std::size_t a = 0; a < t.scans; ++a) {
    const IndexedScan& scan = *window[a];
    const Eigen::Isometry3f sensor_from_odometry = scan.pose().inverse().cast<float>();
    int last = -1;  // the last query's nearest point: the queries come in scan order, near each other
    for (std::size_t k = 0; k < P; ++k) {
      const Eigen::Vector3f seen_at = correction[a] * t.l0[k];
      const Sight sight = sightOf(scan, sensor_from_odometry, seen_at, offsets[a], params, sampling[k]);
      if (sight == Sight::Hidden) continue;
      if (sight == Sight::SeeThrough) {
        ++t.see_through[k];
        continue;
      }
      ++t.visible[k];
      const int j = scan.nearest(seen_at, gate, last);
      if (j < 0) continue;
      last = j;
      t.valid[a * P + k] = 1;
      t.q[a * P + k] = scan.sensorPoints()[static_cast<std::size_t>(j)];
      t.l[a * P + k] = scan.odometryPoints()[static_cast<std::size_t>(j)];
      t.spacing[a * P + k] = scan.spacing()[static_cast<std::size_t>(j)];
      ++t.length[k];
    }
  }
  return t;
}

// ---- propensities ----------------------------------------------------------------------------
/// Rigidity propensity (METHOD.md 4): e_ij(a) = | |q_i(k) - q_j(k)| - |q_i(k+a) - q_j(k+a)| |
/// against the bound b_ij(a) = floor + slide_i(a) + slide_j(a); +1 within the bound in every
/// scan, -1 beyond it by `margin`, linear in between (ambiguous pairs are about zero).
/// A nearest-neighbour correspondence on a surface slides along it by up to half the local
/// sampling distance of the other scan (r * beam_step / 2 facing the beam, more at grazing
/// incidence), plus what the odometry error between the two scans moves it:
///   slide_i(a) = max(spacing_j(a), r_i * angular_resolution) / 2 + |a| (odometry_translation + r_i
///   odometry_rotation).
struct RigidityModel {
  const Tracks& t;
  const ClassifierParams& p;
  // Node-major, so that a pair in propensity() reads two contiguous runs instead of a cache line
  // per scan: node[k * scans + a] = (q_k(a), slide_k(a)), q where k has a correspondence in scan
  // a; seen[k * words + w] bit a % 64 of word w = a / 64: it has one.
  std::vector<Eigen::Vector4f> node;
  std::vector<std::uint64_t> seen;
  std::size_t words = 0;

  RigidityModel(const Tracks& tracks, const ClassifierParams& params, const std::vector<int>& offsets)
      : t(tracks),
        p(params),
        node(tracks.scans * tracks.size(), Eigen::Vector4f::Zero()),
        seen(tracks.size() * ((tracks.scans + 63) / 64), 0),
        words((tracks.scans + 63) / 64) {
    const std::size_t P = t.size(), S = t.scans;
    for (std::size_t a = 0; a < S; ++a) {
      const double sep = std::abs(offsets[a]);
      for (std::size_t k = 0; k < P; ++k) {
        const double r = t.q0[k].norm();
        // a scan's own surface spacing (2D beams: up to ~88 degrees incidence on a straight
        // surface) as it is; else at most that of ~83 degrees (8 beam steps): an isolated point's
        // far neighbours say nothing about how its surface is sampled
        const double beam = r * p.angular_resolution;
        const double spacing = t.spacing[a * P + k];
        const double sampling =
            t.surface_spacing[a] ? std::max(spacing, beam) : std::clamp(spacing, beam, 8.0 * beam + 0.02);
        Eigen::Vector4f& n = node[k * S + a];
        n.w() = static_cast<float>(sampling / 2.0 + sep * (p.odometry_translation + r * p.odometry_rotation));
        if (!t.has(a, k)) continue;
        n.head<3>() = t.q[a * P + k];
        seen[k * words + a / 64] |= std::uint64_t{1} << (a % 64);
      }
    }
  }

  /// slide_k(a) of the formula above.
  float slide(std::size_t a, std::size_t k) const { return node[k * t.scans + a].w(); }

  float propensity(std::size_t i, std::size_t j) const {
    const std::size_t S = t.scans;
    const float d0 = (t.q0[i] - t.q0[j]).norm();
    const float floor = static_cast<float>(p.consistency_floor);
    const Eigen::Vector4f* ni = &node[i * S];
    const Eigen::Vector4f* nj = &node[j * S];
    float worst = -std::numeric_limits<float>::infinity();
    for (std::size_t w = 0; w < words; ++w)
      for (std::uint64_t common = seen[i * words + w] & seen[j * words + w]; common != 0;
           common &= common - 1) {
        const std::size_t a = w * 64 + static_cast<std::size_t>(__builtin_ctzll(common));
        const float e = std::abs(d0 - (ni[a].head<3>() - nj[a].head<3>()).norm());
        const float b = floor + ni[a].w() + nj[a].w();
        worst = std::max(worst, e - b);
      }
    if (worst == -std::numeric_limits<float>::infinity()) return 0.0f;  // no common scan: no evidence
    if (worst <= 0.0f) return 1.0f;
    const auto m = static_cast<float>(p.margin);
    return worst >= m ? -1.0f : 1.0f - 2.0f * worst / m;
  }

  /// Mean consistency bound of a set of tracks (for the rigid-fit check).
  double meanBound(const std::vector<std::size_t>& members) const {
    double s = 0.0;
    std::size_t n = 0;
    for (std::size_t a = 0; a < t.scans; ++a)
      for (std::size_t k : members) {
        s += p.consistency_floor / 2.0 + slide(a, k);
        ++n;
      }
    return n ? s / static_cast<double>(n) : p.consistency_floor;
  }
};

/// Hua 2016 (METHOD.md 3.2-3.4): d_i(a) = |l_i(k) - l_i(k+a)| / delta(k+a), s_i = 1 / sigma_i,
/// p_ij = 1 - (1/t) sum_a |d_i(a) - d_j(a)| (over the scans both are tracked in).
struct HuaModel {
  const Tracks& t;
  std::vector<float> d;     // [a * P + k]
  std::vector<float> size;  // s_k

  HuaModel(const Tracks& tracks, const ClassifierParams& params, const std::vector<int>& offsets)
      : t(tracks), d(tracks.scans * tracks.size(), 0.0f), size(tracks.size(), 1.0f) {
    const std::size_t P = t.size();
    for (std::size_t a = 0; a < t.scans; ++a) {
      const double delta = std::sqrt(params.delta_observation * params.delta_observation +
                                     std::abs(offsets[a]) * params.delta_motion * params.delta_motion);
      for (std::size_t k = 0; k < P; ++k)
        if (t.has(a, k)) d[a * P + k] = static_cast<float>((t.l0[k] - t.l[a * P + k]).norm() / delta);
    }
    for (std::size_t k = 0; k < P; ++k) {
      double mean = 0.0, sq = 0.0;
      int n = 0;
      for (std::size_t a = 0; a < t.scans; ++a)
        if (t.has(a, k)) {
          mean += d[a * P + k];
          ++n;
        }
      if (n == 0) continue;
      mean /= n;
      for (std::size_t a = 0; a < t.scans; ++a)
        if (t.has(a, k)) sq += (d[a * P + k] - mean) * (d[a * P + k] - mean);
      const double sigma = std::sqrt(sq / n);
      size[k] = static_cast<float>(1.0 / std::max(sigma, params.sigma_floor));
    }
  }

  float propensity(std::size_t i, std::size_t j) const {
    const std::size_t P = t.size();
    double s = 0.0;
    int n = 0;
    for (std::size_t a = 0; a < t.scans; ++a)
      if (t.has(a, i) && t.has(a, j)) {
        s += std::abs(d[a * P + i] - d[a * P + j]);
        ++n;
      }
    return n ? static_cast<float>(1.0 - s / n) : 0.0f;
  }
  /// Seeds (METHOD.md 3.6): +1 static (d <= 1 in every scan), -1 dynamic (d > 1 in every scan), 0.
  int seed(std::size_t k) const {
    bool all_small = true, all_large = true;
    for (std::size_t a = 0; a < t.scans; ++a) {
      if (!t.has(a, k)) continue;
      const float v = d[a * t.size() + k];
      all_small &= v <= 1.0f;
      all_large &= v > 1.0f;
    }
    return all_small ? 1 : all_large ? -1 : 0;
  }
};

/// Pair weight of the selected energy: Axelrod-Bennett s_i s_j p_ij, or Eq. 12's p_ij (s_i/s_j + s_j/s_i).
float pairWeight(Energy energy, float p, float si, float sj) {
  return energy == Energy::AxelrodBennett ? si * sj * p : p * (si / sj + sj / si);
}

// ---- the graph over the nodes (fully tracked points) -------------------------------------------
template <typename Model>
SignedGraph buildGraph(const Model& model, const std::vector<std::size_t>& nodes,
                       const std::vector<float>& sizes, const Tracks& tracks,
                       const ClassifierParams& params) {
  SignedGraph g;
  g.n = nodes.size();
  auto w = [&](std::size_t a, std::size_t b) {
    return pairWeight(params.energy, model.propensity(nodes[a], nodes[b]), sizes[a], sizes[b]);
  };
  if (g.n <= params.dense_limit) {
    g.dense = true;
    g.weights.assign(g.n * g.n, 0.0f);
    for (std::size_t a = 0; a < g.n; ++a)
      for (std::size_t b = a + 1; b < g.n; ++b) g.weights[a * g.n + b] = g.weights[b * g.n + a] = w(a, b);
    return g;
  }
  // Sparse (METHOD.md 5): k spatial neighbours plus r random partners a node.
  g.dense = false;
  g.adjacency.assign(g.n, {});
  std::vector<Eigen::Vector3f> positions;
  for (std::size_t k : nodes) positions.push_back(tracks.q0[k]);
  const IndexedScan spatial(positions, Eigen::Isometry3d::Identity());
  std::vector<int> near;
  std::uint64_t state = 0x9E3779B97F4A7C15ull ^ g.n;
  auto random = [&state]() {  // splitmix64: deterministic partners
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  };
  for (std::size_t a = 0; a < g.n; ++a) {
    spatial.nearestK(positions[a], static_cast<std::size_t>(params.sparse_neighbours) + 1, near);
    for (int b : near)
      if (static_cast<std::size_t>(b) != a) g.adjacency[a].push_back({b, 0.0f});
    for (int r = 0; r < params.sparse_random; ++r) {
      const auto b = static_cast<int>(random() % g.n);
      if (static_cast<std::size_t>(b) != a) g.adjacency[a].push_back({b, 0.0f});
    }
  }
  // symmetric, without duplicates, each weight computed once
  std::vector<std::vector<std::pair<int, float>>> sym(g.n);
  for (std::size_t a = 0; a < g.n; ++a)
    for (const auto& e : g.adjacency[a]) {
      sym[a].push_back({e.first, 0.0f});
      sym[static_cast<std::size_t>(e.first)].push_back({static_cast<int>(a), 0.0f});
    }
  for (std::size_t a = 0; a < g.n; ++a) {
    auto& list = sym[a];
    std::sort(list.begin(), list.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    list.erase(std::unique(list.begin(), list.end(),
                           [](const auto& x, const auto& y) { return x.first == y.first; }),
               list.end());
  }
  // each pair's weight computed once, by its lower node; the higher one's list copies it
  auto byNode = [](const std::pair<int, float>& e, int node) { return e.first < node; };
  for (std::size_t a = 0; a < g.n; ++a)
    for (auto& e : sym[a]) {
      const auto b = static_cast<std::size_t>(e.first);
      if (b > a) {
        e.second = w(a, b);
      } else {
        const auto& other = sym[b];
        e.second = std::lower_bound(other.begin(), other.end(), static_cast<int>(a), byNode)->second;
      }
    }
  g.adjacency = std::move(sym);
  return g;
}

/// Worst (over the window's scans) RMS residual of a least-squares rigid fit of the group's
/// reference points onto their correspondences in that scan, all in sensor frames (Umeyama,
/// no scale).
double rigidResidual(const Tracks& t, const std::vector<std::size_t>& members) {
  double worst = 0.0;
  for (std::size_t a = 0; a < t.scans; ++a) {
    std::vector<std::size_t> seen;
    for (std::size_t k : members)
      if (t.has(a, k)) seen.push_back(k);
    if (seen.size() < 3) continue;
    Eigen::Matrix3Xd src(3, seen.size()), dst(3, seen.size());
    for (std::size_t m = 0; m < seen.size(); ++m) {
      src.col(static_cast<Eigen::Index>(m)) = t.q0[seen[m]].cast<double>();
      dst.col(static_cast<Eigen::Index>(m)) = t.q[a * t.size() + seen[m]].cast<double>();
    }
    const Eigen::Matrix4d T = Eigen::umeyama(src, dst, false);
    const Eigen::Matrix3Xd moved = (T.topLeftCorner<3, 3>() * src).colwise() + T.topRightCorner<3, 1>();
    worst = std::max(worst, std::sqrt((moved - dst).colwise().squaredNorm().mean()));
  }
  return worst;
}

/// Objects as small as a person (Euclidean clusters within `object_extent`, separate from the
/// walls) move as one: when at least `object_share` of such a cluster is dynamic, all of it is (a
/// planted foot is still while its walker moves on).
void smoothObjects(const std::vector<Eigen::Vector3f>& points, const ClassifierParams& params,
                   std::vector<std::int8_t>& decided, std::vector<Evidence>& evidence) {
  const IndexedScan spatial(points, Eigen::Isometry3d::Identity());
  const auto radius = static_cast<float>(params.object_gap);
  std::vector<int> cluster_of(points.size(), -1), near, members;
  for (std::size_t seed = 0; seed < points.size(); ++seed) {
    if (cluster_of[seed] >= 0) continue;
    members.assign(1, static_cast<int>(seed));
    cluster_of[seed] = static_cast<int>(seed);
    Eigen::Vector3f lo = points[seed], hi = points[seed];
    for (std::size_t m = 0; m < members.size(); ++m) {
      spatial.within(points[static_cast<std::size_t>(members[m])], radius, near);
      for (int j : near) {
        if (cluster_of[static_cast<std::size_t>(j)] >= 0) continue;
        cluster_of[static_cast<std::size_t>(j)] = static_cast<int>(seed);
        members.push_back(j);
        lo = lo.cwiseMin(points[static_cast<std::size_t>(j)]);
        hi = hi.cwiseMax(points[static_cast<std::size_t>(j)]);
      }
    }
    if ((hi - lo).norm() > params.object_extent) continue;
    std::size_t dynamic = 0;
    for (int m : members) dynamic += decided[static_cast<std::size_t>(m)] == 1;
    if (dynamic == 0 ||
        static_cast<double>(dynamic) < params.object_share * static_cast<double>(members.size()))
      continue;
    for (int m : members)
      if (decided[static_cast<std::size_t>(m)] != 1) {
        decided[static_cast<std::size_t>(m)] = 1;
        evidence[static_cast<std::size_t>(m)] = Evidence::Object;
      }
  }
}

// ---- the window's stages ------------------------------------------------------------------------
/// The window's evidence: the scans within reach of the reference's viewpoint whose alignment to
/// the reference holds (odometry only seeds it; where the odometry is off by more than the
/// alignment recovers, the scan explains little of the reference and says nothing).
struct EvidenceScans {
  std::vector<const IndexedScan*> scans;
  std::vector<int> offsets;
  std::vector<Eigen::Isometry3f> corrections;
};

EvidenceScans evidenceScans(const IndexedScan& reference, const std::vector<const IndexedScan*>& window,
                            const std::vector<int>& window_offsets, const ClassifierParams& params) {
  EvidenceScans near;
  const auto gate = static_cast<float>(params.gate_radius);
  const auto inlier_distance = static_cast<float>(2.0 * params.consistency_floor);
  for (std::size_t a = 0; a < window.size(); ++a) {
    const double apart =
        (window[a]->matchedPose().translation() - reference.matchedPose().translation()).norm();
    if (params.window_reach > 0.0 && apart > params.window_reach) continue;
    Eigen::Isometry3f correction = Eigen::Isometry3f::Identity();
    if (params.align_window) {
      double share = 1.0;
      correction = alignToWindowScan(reference.odometryPoints(), *window[a], gate, inlier_distance, &share);
      // the scans' matched poses as a second start: ref odometry frame -> its sensor -> matched
      // frame -> scan a's sensor -> scan a's odometry frame; the start that explains more wins
      const Eigen::Isometry3f seed = (window[a]->pose() * window[a]->matchedPose().inverse() *
                                      reference.matchedPose() * reference.pose().inverse())
                                         .cast<float>();
      const Eigen::AngleAxisf turn(seed.linear());
      if (seed.translation().norm() > 0.01f || std::abs(turn.angle()) > 0.005f) {
        double matched_share = 0.0;
        const Eigen::Isometry3f matched = alignToWindowScan(reference.odometryPoints(), *window[a], gate,
                                                            inlier_distance, &matched_share, seed);
        if (matched_share > share + kMatchedStartMargin) {
          share = matched_share;
          correction = matched;
        }
      }
      if (share < params.min_alignment_share) continue;
    }
    near.scans.push_back(window[a]);
    near.offsets.push_back(window_offsets[a]);
    near.corrections.push_back(correction);
  }
  return near;
}

/// The graph's nodes: points tracked in every scan that sees their place, in at least half the
/// window, never seen through. Counts the partially tracked and untracked others in `result`.
std::vector<std::size_t> graphNodes(const Tracks& tracks, WindowResult& result) {
  std::vector<std::size_t> nodes;
  const int min_track = std::max(1, static_cast<int>((tracks.scans + 1) / 2));
  for (std::size_t k = 0; k < tracks.size(); ++k) {
    if (tracks.length[k] == tracks.visible[k] && tracks.length[k] >= min_track && tracks.see_through[k] == 0)
      nodes.push_back(k);
    else if (tracks.length[k] > 0)
      ++result.partial;
    else
      ++result.untracked;
  }
  result.nodes = nodes.size();
  return nodes;
}

/// The two groups of a solved graph (x = 0 / 1), as track indices.
struct Groups {
  std::vector<std::size_t> members[2];
  int static_group = 0;
  const std::vector<std::size_t>& statics() const { return members[static_group]; }
};

/// \brief The project's propensity: pair rigidity (METHOD.md 3.2-3.5), with the evidence that
/// comes with it (seen-through places, displacement off the static core, object smoothing).
class RigidityPolicy {
 public:
  static constexpr bool kKeepBothGroups = false;
  RigidityPolicy(const Tracks& tracks, const ClassifierParams& params, const std::vector<int>& offsets)
      : tracks_(tracks), params_(params), model_(tracks, params, offsets) {}
  std::vector<float> sizes(const std::vector<std::size_t>& nodes) const {
    return std::vector<float>(nodes.size(), 1.0f);
  }
  SignedGraph graph(const std::vector<std::size_t>& nodes, const std::vector<float>& sizes) const {
    return buildGraph(model_, nodes, sizes, tracks_, params_);
  }
  /// The start of the descent: every node in group 0.
  void start(const std::vector<std::size_t>&, const std::vector<float>&, std::vector<std::uint8_t>&) const {}
  /// The group holding the largest rigid set, its rigid fit within the noise; sets reliability.
  void chooseStaticGroup(Groups& g, const std::vector<std::size_t>& nodes, const std::vector<std::uint8_t>&,
                         WindowResult& result) const {
    if (nodes.empty()) return;
    auto isRigid = [&](int gi, double& residual) {
      residual = rigidResidual(tracks_, g.members[gi]);
      return g.members[gi].size() >= 3 &&
             residual <= params_.rigid_fit_factor * model_.meanBound(g.members[gi]);
    };
    double res[2] = {0.0, 0.0};
    const bool rigid_group[2] = {isRigid(0, res[0]), isRigid(1, res[1])};
    if (!rigid_group[g.static_group] && rigid_group[1 - g.static_group]) g.static_group = 1 - g.static_group;
    result.reliable = rigid_group[g.static_group];
    result.rigid_residual = res[g.static_group];
  }
  /// Point-to-core rigidity: re-align every window scan on the static nodes alone, then a point
  /// whose correspondence is off its predicted place by more than its slide bound in most scans
  /// has moved, whatever its pairs said (a slow mover shifts few pair distances beyond the bound).
  std::vector<std::uint8_t> moved(const Groups& g) const {
    const std::size_t P = tracks_.size();
    std::vector<std::uint8_t> moved(P, 0);
    std::vector<Eigen::Isometry3f> core_alignment = tracks_.correction;
    for (std::size_t a = 0; a < tracks_.scans; ++a) {
      std::vector<Eigen::Vector3f> src, dst;
      for (std::size_t k : g.statics())
        if (tracks_.has(a, k)) {
          src.push_back(tracks_.l0[k]);
          dst.push_back(tracks_.l[a * P + k]);
        }
      if (src.size() >= 10) core_alignment[a] = rigidFit(src, dst);
    }
    for (std::size_t k = 0; k < P; ++k) {
      if (tracks_.length[k] == 0) continue;
      int off = 0;
      for (std::size_t a = 0; a < tracks_.scans; ++a) {
        if (!tracks_.has(a, k)) continue;
        const float residual = (core_alignment[a] * tracks_.l0[k] - tracks_.l[a * P + k]).norm();
        const float bound = static_cast<float>(params_.consistency_floor) + model_.slide(a, k);
        off += residual > bound + static_cast<float>(params_.displacement_excess);
      }
      // Motion evidence of both kinds together: scans that see through the point's place, and
      // tracked scans off the core's motion, against every scan that had it in view.
      const int evidence = off + tracks_.see_through[k];
      moved[k] = (evidence >= 2 && 4 * evidence >= tracks_.visible[k] + tracks_.see_through[k]) ? 1 : 0;
    }
    return moved;
  }
  /// Free space where the point was: it moved (the project's evidence, not Hua's).
  bool seenThrough(std::size_t k) const { return tracks_.seenThrough(k); }
  /// A partially tracked point: the vote of its propensities to static partners.
  std::int8_t partial(std::size_t k, const std::vector<std::size_t>& partners) const {
    double vote = 0.0;
    for (std::size_t j : partners) vote += model_.propensity(k, j);
    return vote < 0.0 ? 1 : 0;
  }
  /// Points off the core's motion are dynamic; then objects move as one.
  void finish(const std::vector<std::uint8_t>& moved, std::vector<std::int8_t>& decided,
              std::vector<Evidence>& evidence) const {
    for (std::size_t k = 0; k < decided.size(); ++k)
      if (moved[k] && decided[k] != 1) {
        decided[k] = 1;
        evidence[k] = Evidence::Displacement;
      }
    if (params_.object_extent > 0.0) smoothObjects(tracks_.q0, params_, decided, evidence);
  }

 private:
  const Tracks& tracks_;
  const ClassifierParams& params_;
  RigidityModel model_;
};

/// \brief The published propensity (Hua et al. 2016): displacements over the window, seeds and
/// a greedy start, the static group the one holding the static seeds.
class HuaPolicy {
 public:
  static constexpr bool kKeepBothGroups = true;  // the published method requires two non-empty groups
  HuaPolicy(const Tracks& tracks, const ClassifierParams& params, const std::vector<int>& offsets)
      : tracks_(tracks), params_(params), model_(tracks, params, offsets) {}
  std::vector<float> sizes(const std::vector<std::size_t>& nodes) const {
    std::vector<float> sizes(nodes.size());
    for (std::size_t n = 0; n < nodes.size(); ++n) sizes[n] = model_.size[nodes[n]];
    return sizes;
  }
  SignedGraph graph(const std::vector<std::size_t>& nodes, const std::vector<float>& sizes) const {
    return buildGraph(model_, nodes, sizes, tracks_, params_);
  }
  /// Seeds, then greedy assignment one by one by frustration
  /// F_i(c) = (1/s_i) sum_{j assigned} s_j p_ij [c != x_j].
  void start(const std::vector<std::size_t>& nodes, const std::vector<float>& sizes,
             std::vector<std::uint8_t>& x) const {
    std::vector<int> assigned(nodes.size(), -1);
    for (std::size_t n = 0; n < nodes.size(); ++n) {
      const int s = model_.seed(nodes[n]);
      if (s != 0) assigned[n] = s > 0 ? 0 : 1;
    }
    for (std::size_t n = 0; n < nodes.size(); ++n) {
      if (assigned[n] >= 0) continue;
      double f[2] = {0.0, 0.0};
      for (std::size_t m = 0; m < nodes.size(); ++m) {
        if (assigned[m] < 0 || m == n) continue;
        const double sp = sizes[m] * model_.propensity(nodes[n], nodes[m]) / sizes[n];
        f[1 - assigned[m]] += sp;  // being in the other group than m costs s_m p_nm / s_n
      }
      assigned[n] = f[0] <= f[1] ? 0 : 1;
    }
    for (std::size_t n = 0; n < nodes.size(); ++n) x[n] = static_cast<std::uint8_t>(assigned[n]);
  }
  /// The published rule: the group holding the static seeds.
  void chooseStaticGroup(Groups& g, const std::vector<std::size_t>& nodes, const std::vector<std::uint8_t>& x,
                         WindowResult&) const {
    std::size_t seeds[2] = {0, 0};
    for (std::size_t n = 0; n < nodes.size(); ++n) seeds[x[n]] += model_.seed(nodes[n]) > 0;
    if (seeds[0] != seeds[1]) g.static_group = seeds[0] > seeds[1] ? 0 : 1;
  }
  std::vector<std::uint8_t> moved(const Groups&) const {
    return std::vector<std::uint8_t>(tracks_.size(), 0);
  }
  bool seenThrough(std::size_t) const { return false; }
  /// A partially tracked point: the displacement rule (its seed).
  std::int8_t partial(std::size_t k, const std::vector<std::size_t>&) const {
    return model_.seed(k) < 0 ? 1 : 0;
  }
  void finish(const std::vector<std::uint8_t>&, std::vector<std::int8_t>&, std::vector<Evidence>&) const {}

 private:
  const Tracks& tracks_;
  const ClassifierParams& params_;
  HuaModel model_;
};

/// The two groups (x) that minimise the graph's energy: exact, or a start (spectral: the nodes
/// small in the leading eigenvector together; else the policy's) refined by single-node descent.
template <typename Policy>
std::vector<std::uint8_t> solve(const SignedGraph& graph, const Policy& policy,
                                const std::vector<std::size_t>& nodes, const std::vector<float>& sizes,
                                Solver solver) {
  std::vector<std::uint8_t> x(nodes.size(), 0);
  if (solver == Solver::Exact) return exactMinimum(graph, Policy::kKeepBothGroups);
  if (solver == Solver::Spectral) {
    const auto v = leadingEigenvector(graph);
    double top = 0.0;
    for (double a : v) top = std::max(top, std::abs(a));
    for (std::size_t n = 0; n < x.size(); ++n) x[n] = std::abs(v[n]) < 0.2 * top ? 1 : 0;
  } else {
    policy.start(nodes, sizes, x);
  }
  descend(graph, x, Policy::kKeepBothGroups);
  return x;
}

/// The points no graph decided: seen through (dynamic), partially tracked (the policy), untracked
/// (the majority of decided neighbours in the reference scan, else static).
template <typename Policy>
void decideTheRest(const Tracks& tracks, const Policy& policy, const Groups& groups,
                   const ClassifierParams& params, std::vector<std::int8_t>& decided, WindowResult& result) {
  const std::size_t P = tracks.size();
  const auto& statics = groups.statics();
  std::vector<std::size_t> partners;
  const std::size_t step =
      std::max<std::size_t>(1, statics.size() / static_cast<std::size_t>(std::max(1, params.vote_partners)));
  for (std::size_t s = 0; s < statics.size(); s += step) partners.push_back(statics[s]);
  for (std::size_t k = 0; k < P; ++k) {
    if (decided[k] >= 0) continue;
    if (policy.seenThrough(k)) {
      decided[k] = 1;
      result.evidence[k] = Evidence::SeeThrough;
      continue;
    }
    if (tracks.length[k] == 0) continue;
    result.evidence[k] = Evidence::PartialTrack;
    decided[k] = policy.partial(k, partners);
  }
  if (result.untracked == 0) return;
  std::vector<Eigen::Vector3f> positions(tracks.q0);
  const IndexedScan spatial(positions, Eigen::Isometry3d::Identity());
  std::vector<int> near;
  for (std::size_t k = 0; k < P; ++k) {
    if (decided[k] >= 0) continue;
    spatial.within(tracks.q0[k], static_cast<float>(params.neighbour_radius), near);
    int votes[2] = {0, 0};
    for (int j : near)
      if (decided[static_cast<std::size_t>(j)] >= 0 && tracks.length[static_cast<std::size_t>(j)] > 0)
        ++votes[decided[static_cast<std::size_t>(j)]];
    decided[k] = votes[1] > votes[0] ? 1 : 0;
    if (votes[0] + votes[1] > 0) result.evidence[k] = Evidence::Neighbours;
  }
}

/// The stages after tracking, for one propensity: nodes, graph, solution, the static group, the
/// points off the graph, the policy's last word.
template <typename Policy>
void classifyTracks(const Tracks& tracks, const std::vector<int>& offsets, const ClassifierParams& params,
                    SignedGraph* graph_out, WindowResult& result) {
  const std::size_t P = tracks.size();
  const std::vector<std::size_t> nodes = graphNodes(tracks, result);
  const Policy policy(tracks, params, offsets);
  const std::vector<float> sizes = policy.sizes(nodes);
  const SignedGraph graph = policy.graph(nodes, sizes);
  result.sparse = !graph.dense;
  if (graph_out) *graph_out = graph;
  const std::vector<std::uint8_t> x = solve(graph, policy, nodes, sizes, params.solver);
  result.energy = cutEnergy(graph, x);
  Groups groups;
  for (std::size_t n = 0; n < nodes.size(); ++n) groups.members[x[n]].push_back(nodes[n]);
  groups.static_group = groups.members[0].size() >= groups.members[1].size() ? 0 : 1;
  policy.chooseStaticGroup(groups, nodes, x, result);
  if (tracks.scans == 0 || nodes.size() < 3) result.reliable = false;
  const std::vector<std::uint8_t> moved = policy.moved(groups);
  std::vector<std::int8_t> decided(P, -1);  // 0 static, 1 dynamic
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    decided[nodes[n]] = x[n] == groups.static_group ? 0 : 1;
    result.evidence[nodes[n]] = Evidence::Graph;
  }
  decideTheRest(tracks, policy, groups, params, decided, result);
  policy.finish(moved, decided, result.evidence);
  std::size_t static_points = 0;
  for (std::size_t k = 0; k < P; ++k) {
    result.labels[k] = decided[k] == 1 ? Label::Dynamic : Label::Static;
    static_points += decided[k] != 1;
  }
  // Movers fill the view: what is left static is too little to trust as the static structure.
  if (static_cast<double>(static_points) < params.min_static_share * static_cast<double>(P))
    result.reliable = false;
}

}  // namespace

// ---- the whole window ------------------------------------------------------------------------------
WindowResult classifyWindow(const IndexedScan& reference, const std::vector<const IndexedScan*>& window,
                            const std::vector<int>& window_offsets, const ClassifierParams& params,
                            const std::vector<int>& query, SignedGraph* graph_out) {
  if (window_offsets.size() != window.size()) throw std::invalid_argument("one offset per window scan");
  const EvidenceScans near = evidenceScans(reference, window, window_offsets, params);
  WindowResult result;
  result.window_scans = near.scans.size();
  if (near.scans.size() < params.min_window) {
    const std::size_t P = query.empty() ? reference.size() : query.size();
    result.labels.assign(P, Label::Static);
    result.evidence.assign(P, Evidence::None);
    result.reliable = false;
    result.abstained = true;
    return result;
  }
  const Tracks tracks = findTracks(reference, near.scans, near.offsets, near.corrections, params, query);
  result.labels.assign(tracks.size(), Label::Static);
  result.evidence.assign(tracks.size(), Evidence::None);
  if (tracks.size() == 0) return result;
  if (params.propensity == Propensity::Rigidity)
    classifyTracks<RigidityPolicy>(tracks, near.offsets, params, graph_out, result);
  else
    classifyTracks<HuaPolicy>(tracks, near.offsets, params, graph_out, result);
  return result;
}

}  // namespace landscape
