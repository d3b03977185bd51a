#pragma once
/// \file landscape_classifier.h  Static / dynamic classification of the points of a scan from a
/// window of scans, with the landscape theory of aggregation (Axelrod & Bennett 1993; Hua et al.
/// 2016). See docs/METHOD.md of the project brief, sections 3-5, for the equations cited here.

#include <cstdint>
#include <string>
#include <vector>

#include "landscape/core/labels.h"
#include "landscape/core/point_index.h"

namespace landscape {

/// How the propensity p_ij of two points is measured.
enum class Propensity {
  Rigidity,  ///< pair distances kept in every scan's own sensor frame (default; METHOD.md 4)
  Hua2016,   ///< displacement in the odometry frame over the pose uncertainty (METHOD.md 3)
};
/// Which energy the descent minimises.
enum class Energy {
  AxelrodBennett,  ///< E = sum_{i<j} s_i s_j p_ij [x_i != x_j]   (Axelrod-Bennett)
  Eq12,            ///< E = sum_{i<j} p_ij (s_i/s_j + s_j/s_i) [x_i != x_j]   (Hua 2016, Eq. 12)
};
/// How the two-group partition is found.
enum class Solver {
  Descent,   ///< myopic single-flip descent with incremental gains, from the method's own start
  Spectral,  ///< leading eigenvector of the non-negative compatibility matrix, polished by descent
  Exact,     ///< brute force over every partition (at most kExactSolverLimit nodes; tests)
};

std::string propensityName(Propensity p);
std::string energyName(Energy e);
std::string solverName(Solver s);
/// Every name, in the order of the enum (the CLI's choices).
std::vector<std::string> propensityNames();
std::vector<std::string> energyNames();
std::vector<std::string> solverNames();
/// \throws std::invalid_argument for an unknown name.
Propensity parsePropensity(const std::string& name);
Energy parseEnergy(const std::string& name);
Solver parseSolver(const std::string& name);

constexpr std::size_t kExactSolverLimit = 22;

/// \brief Every parameter of the classifier, with its default. The CLI's --help shows these.
struct ClassifierParams {
  Propensity propensity = Propensity::Rigidity;
  Energy energy = Energy::AxelrodBennett;
  Solver solver = Solver::Spectral;
  // ---- the window's evidence: scans far from the reference see other surfaces (another side of a
  //      corner, another slice of sloped ground, through foliage), which the bounds below do not
  //      model; a window with too few near scans gives no evidence, and the filter abstains.
  double window_reach =
      1.5;  ///< m: window scans whose sensor is farther from the reference's are left out (0: no limit)
  std::size_t min_window = 4;  ///< fewer window scans than this within reach: every point static (abstained)
  /// A window scan whose alignment to the reference leaves less than this share of the reference
  /// points within 2 consistency_floor of its points is left out (its odometry was off by more
  /// than the alignment recovers). 0: every scan kept.
  double min_alignment_share = 0.2;
  /// Streams of 2D scans (ScanStreamClassifier): the window's poses chain the odometry steps
  /// refined by matching each scan onto the previous one, so that a wrong odometry (fr079's runs
  /// its wheels report backwards) does not misalign the window.
  bool chain_scans = true;
  /// Correspondence gate: nearest neighbour in the odometry frame within this radius (m).
  double gate_radius = 0.5;
  // ---- rigidity noise bound: b_ij(a) = consistency_floor + slide_i(a) + slide_j(a) with
  //      slide_i(a) = sampling_i(a) / 2 + |a| * (odometry_translation + r_i * odometry_rotation);
  //      the separation terms cover what moves a correspondence as scans grow apart: the
  //      viewpoint change (other samples of the same surface) and the alignment error left after
  //      each window scan is aligned to the reference by trimmed ICP (odometry only seeds it).
  double consistency_floor = 0.05;       ///< m: range noise of both points, both scans
  double angular_resolution = 0.017453;  ///< rad between beams (a wall point slides r * step / 2)
  double odometry_translation = 0.01;    ///< m of correspondence error per scan of separation
  double odometry_rotation = 0.002;      ///< rad of correspondence error per scan of separation
  double margin = 0.10;                  ///< m beyond the bound at which p_ij reaches -1
  /// A window scan sees through a point's place (evidence that it moved) only when no beam within
  /// e = consistency_floor + see_through_spread * |a| * (odometry_translation + r *
  /// odometry_rotation) sideways of it returns at its range; narrower than the full separation
  /// term (1), which lost simulated sparse walkers (recall 0.93), wide enough that chairs and table
  /// legs the alignment moves off their beams are not seen through (fr079 with medium drift:
  /// 5.4 % of the returns dynamic with the beam and its two neighbours only, 2.7 % at 0.5).
  double see_through_spread = 0.5;
  bool align_window = true;  ///< correct the odometry to each window scan by trimmed ICP
  // ---- hua2016: delta(a) = sqrt(delta_observation^2 + |a| delta_motion^2)
  double delta_observation = 0.05;  ///< m
  double delta_motion = 0.03;       ///< m per sqrt(scan)
  double sigma_floor = 0.05;        ///< floor of sigma_i in s_i = 1 / sigma_i
  // ---- graph size
  std::size_t dense_limit = 1500;  ///< nodes beyond which the graph is sparse
  int sparse_neighbours = 8;       ///< spatial neighbours a node (sparse graph)
  int sparse_random = 16;          ///< random partners a node (sparse graph)
  // ---- points without a full track and labelling
  int vote_partners = 32;         ///< static nodes a partially tracked point is compared with
  double neighbour_radius = 0.3;  ///< m: untracked points take the label of decided neighbours
  double rigid_fit_factor = 3.0;  ///< unreliable when the static fit RMS exceeds factor * mean bound
  double min_static_share = 0.2;  ///< unreliable when fewer of the points than this are static
  double displacement_excess =
      0.025;                   ///< m beyond its slide bound a correspondence must be to count as moved
  double object_gap = 0.25;    ///< m: points closer than this belong to one cluster
  double object_extent = 1.0;  ///< m: clusters at most this large move as one (0: off)
  double object_share = 0.5;   ///< share of a cluster that must be dynamic for all of it to be
};

/// What decided a point's label.
enum class Evidence : std::uint8_t {
  Graph,          ///< a node of the graph (tracked wherever its place was in view)
  PartialTrack,   ///< tracked in some scans only: compared with the static nodes
  SeeThrough,     ///< later or earlier beams pass through its place: it moved away
  Displacement,   ///< its correspondences are off the static core's rigid motion: it moved
  Object,         ///< part of a person-sized cluster that is mostly dynamic
  Neighbours,     ///< untracked: the majority of its decided neighbours
  Ground,         ///< on the ground plane under a 3D LiDAR: static, not a node
  GroundContact,  ///< in the ground band but above its noise, under a dynamic node: a mover's foot or wheel
  None,           ///< untracked and alone: static (no evidence of motion)
};

/// The evidence's name (graph, partial-track, see-through, displacement, object, neighbours, ground,
/// ground-contact, none).
std::string evidenceName(Evidence e);

/// \brief What one window's classification found.
struct WindowResult {
  std::vector<Label> labels;       ///< Static or Dynamic for every reference point
  std::vector<Evidence> evidence;  ///< what decided each label
  bool reliable = true;            ///< false when no group is clearly rigid (e.g. a crowd fills the view)
  std::size_t nodes = 0;           ///< fully tracked points (graph nodes)
  std::size_t partial = 0;         ///< points tracked in some scans of the window only
  std::size_t untracked = 0;       ///< points with no correspondence at all
  double rigid_residual = 0.0;     ///< RMS residual (m) of the static group's rigid fit, worst scan
  double energy = 0.0;             ///< energy of the final partition
  bool sparse = false;             ///< the sparse graph was used
  std::size_t window_scans = 0;    ///< window scans within window_reach (the evidence used)
  bool abstained = false;          ///< fewer than min_window scans within reach: every point static
};

struct SignedGraph;

/// \brief Classifies every point of `reference` from the scans of `window` (any order, earlier
/// or later scans; `window_offsets[a]` is scan a's distance in scans from the reference, used by
/// the noise bounds). Points listed in `query` are classified (all when empty); the others of the
/// reference scan are ignored. With `graph`, also hands back the node graph it solved
/// (benchmarks compare other solvers on it).
WindowResult classifyWindow(const IndexedScan& reference, const std::vector<const IndexedScan*>& window,
                            const std::vector<int>& window_offsets, const ClassifierParams& params,
                            const std::vector<int>& query = {}, SignedGraph* graph = nullptr);

// ---- building blocks, exposed for tests and benchmarks ----------------------------------------

/// \brief A weighted undirected graph: dense (n x n) or sparse (adjacency lists).
struct SignedGraph {
  std::size_t n = 0;
  bool dense = true;
  std::vector<float> weights;                                 ///< dense: row-major n x n, zero diagonal
  std::vector<std::vector<std::pair<int, float>>> adjacency;  ///< sparse
  float weight(std::size_t i, std::size_t j) const;           ///< dense only
  template <typename F>
  void forEachNeighbour(std::size_t i, F&& f) const {
    if (dense) {
      const float* row = weights.data() + i * n;
      for (std::size_t j = 0; j < n; ++j)
        if (j != i && row[j] != 0.0f) f(static_cast<int>(j), row[j]);
    } else {
      for (const auto& [j, w] : adjacency[i]) f(j, w);
    }
  }
};

/// E(x) = sum_{i<j} w_ij [x_i != x_j], x_i in {0, 1}.
double cutEnergy(const SignedGraph& g, const std::vector<std::uint8_t>& x);
/// Single-flip descent from `x` with incremental gains g_k = sum_same w_kj - sum_other w_kj
/// (METHOD.md 5): flips while some g_k < 0. With `keep_both_groups`, never empties a group.
void descend(const SignedGraph& g, std::vector<std::uint8_t>& x, bool keep_both_groups = false);
/// Leading eigenvector of max(w, 0) by power iteration.
std::vector<double> leadingEigenvector(const SignedGraph& g, int iterations = 100);
/// The exact minimum of cutEnergy over every partition (n <= kExactSolverLimit).
std::vector<std::uint8_t> exactMinimum(const SignedGraph& g, bool keep_both_groups = false);

}  // namespace landscape
