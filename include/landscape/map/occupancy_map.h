#pragma once
/// \file occupancy_map.h  OctoMap occupancy maps of the static points: insertion with ray casting
/// from the sensor origin (free space along every beam, no-return beams up to a clearing range),
/// exports (.bt, .ot, map_server PGM + YAML projection, PCD of the static points).

#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "landscape/core/flat_key_map.h"
#include "landscape/core/labels.h"
#include "landscape/core/pose.h"
#include "landscape/core/scan.h"
#include "landscape/map/occupancy_grid.h"

namespace landscape {

/// How scans go into the tree. All three give the same leaf log-odds (tests prove it).
enum class MapInsertion {
  Plain,    ///< octomap::OcTree::insertPointCloud per scan (the baseline)
  Lazy,     ///< the same with lazy_eval, one updateInnerOccupancy() at the end
  Batched,  ///< per scan the same free / occupied key sets as OcTree::computeUpdate, applied to a
            ///< hash table of leaf log-odds with OctoMap's clamped update; the table goes into the
            ///< tree once (setNodeValue, lazy) at the end
};
std::string mapInsertionName(MapInsertion m);
/// plain, lazy, batched (the CLI's choices).
std::vector<std::string> mapInsertionNames();
MapInsertion parseMapInsertion(const std::string& name);

/// Leaf sizes a map may have (m). OctoMap's keys are 16 bits, so a leaf of 1 mm spans 65 m in
/// all; below 1 cm a map of a room takes minutes and one of a street does not fit (issue #21:
/// 1e-9 gave an empty map with exit 0, 1e-4 ran for minutes).
constexpr double kMinMapResolution = 0.01;
constexpr double kMaxMapResolution = 10.0;
/// The leaf size of a 3D sequence's map by default (m): the KTH DynamicMap benchmark's, where
/// the 2D logs keep MapParams' 0.05 (at 0.05 a street took 304 s and 4.4 GB and scored a lower
/// AA than at 0.1: 96.62 against 97.24, issue #18).
constexpr double kSequenceMapResolution = 0.1;

/// OctoMap's defaults (OccupancyOcTreeBase's constructor) and the project's ranges.
struct MapParams {
  double resolution = 0.05;      ///< m, leaf size (kMinMapResolution to kMaxMapResolution)
  double prob_hit = 0.7;         ///< P(occupied | return in the cell)
  double prob_miss = 0.4;        ///< P(occupied | beam through the cell)
  double clamping_min = 0.1192;  ///< probability clamps of the log-odds
  double clamping_max = 0.971;
  double occupancy_threshold = 0.5;
  double max_range = -1.0;      ///< m, returns farther away only clear space up to here (< 0: no limit)
  double clearing_range = 4.0;  ///< m, no-return beams clear space up to here (0: they clear nothing)
  MapInsertion insertion = MapInsertion::Batched;
  /// m: > 0 casts the free-space ray of one return per cube of this edge (the first of the
  /// scan to reach it), every return still marking its own cell occupied (batched insertion
  /// only); 0: every return casts its ray, as OctoMap does. A coarse ray voxel trades free space
  /// right next to the surfaces for far fewer rays on dense 3D scans.
  double ray_voxel = 0.0;
};

/// Share of a log's returns that a 2D map's data-chosen max range keeps as surfaces: the farthest
/// 0.1 % only clear space (stray long returns through glass drew long spikes across map.png).
constexpr double kMaxRangeQuantile = 0.999;
/// Bin width (m) of the range survey; the chosen max range is rounded up to it.
constexpr double kRangeSurveyBin = 0.5;

/// \brief The max range of a 2D map chosen from a log's scans (`--max-range auto`): the
/// kMaxRangeQuantile quantile of the returns' ranges, rounded up to kRangeSurveyBin, and never
/// beyond the sensor's no-return reading (CARMEN PARAM or sentinel, LaserScan range_max).
class RangeSurvey {
 public:
  void add(const Scan& scan);
  /// The max range (m); < 0 (no limit) before any return was seen.
  double maxRange() const;
  std::size_t returns() const { return returns_; }

 private:
  std::vector<std::size_t> bins_;
  std::size_t returns_ = 0;
  double sensor_max_ = 0.0;
};

/// \brief Builds an octomap::OcTree scan by scan. Points and origins are in the map frame.
class OccupancyMapBuilder {
 public:
  explicit OccupancyMapBuilder(const MapParams& settings);

  /// One scan: `hits` (returns, cast from `origin` and occupied at their end) and `clear_ends`
  /// (the directions of no-return beams, given as any point along the beam: space is cleared to
  /// clearing_range along them). Per scan a cell is updated once, occupied winning over free.
  void insert(const std::vector<Eigen::Vector3f>& hits, const std::vector<Eigen::Vector3f>& clear_ends,
              const Eigen::Vector3f& origin);

  /// Finishes pending updates (inner nodes, pruning) and returns the tree.
  octomap::OcTree& tree();
  const MapParams& settings() const { return settings_; }
  std::size_t scans() const { return scans_; }
  std::size_t points() const { return points_; }

 private:
  /// The leaves of 8 x 8 x 8 neighbouring keys (OctoMap's finest level) in one block: a ray
  /// crosses about 10 cells of a brick in a row, so it looks a brick up once and then sets bits
  /// of one 64-byte mask per cell, where a table of single cells cost a cache miss per cell.
  static constexpr unsigned kBrickBits = 3, kBrickCells = 1u << (3 * kBrickBits);
  struct Brick {
    using Mask = std::array<std::uint64_t, kBrickCells / 64>;
    std::uint64_t key = 0;                      ///< the brick's packed key (each axis's key >> kBrickBits)
    std::uint32_t stamp = 0;                    ///< the update (scan) that last touched it
    alignas(64) Mask free{};                    ///< this update's cells: traversed by a ray ...
    alignas(64) Mask occupied{};                ///< ... or holding a return (occupied wins over free)
    Mask known{};                               ///< cells updated at least once: the tree's leaves
    std::array<float, kBrickCells> log_odds{};  ///< a new leaf starts at 0, as in OctoMap
  };
  static std::uint64_t pack(unsigned k0, unsigned k1, unsigned k2) {
    return std::uint64_t{k0} | (std::uint64_t{k1} << 16) | (std::uint64_t{k2} << 32);
  }
  /// The brick holding `key`, created when new (the last brick is cached: rays stay in one).
  Brick& brickOf(const octomap::OcTreeKey& key) {
    const std::uint64_t packed = pack(key[0] >> kBrickBits, key[1] >> kBrickBits, key[2] >> kBrickBits);
    return last_brick_ && last_brick_->key == packed ? *last_brick_ : findBrick(packed);
  }
  Brick& findBrick(std::uint64_t packed);
  /// Marks the free cells of the ray from `origin` to `end` (the end's cell excluded).
  void castRay(const octomap::point3d& origin, const octomap::point3d& end);
  /// Marks one cell for this scan's update (occupied wins over free).
  void touch(const octomap::OcTreeKey& key, bool occupied) {
    Brick& b = brickOf(key);
    if (b.stamp != stamp_) {
      b.stamp = stamp_;
      touched_.push_back(&b);
    }
    constexpr unsigned m = (1u << kBrickBits) - 1;
    const unsigned cell = (key[0] & m) | (key[1] & m) << kBrickBits | (key[2] & m) << (2 * kBrickBits);
    (occupied ? b.occupied : b.free)[cell >> 6] |= std::uint64_t{1} << (cell & 63);
  }
  /// Applies the update of every cell this scan touched and clears the marks.
  void applyTouched();
  /// OctoMap's clamped log-odds update (OccupancyOcTreeBase::updateNode and updateNodeLogOdds).
  void apply(float& log_odds, float update) const;
  void castScan(const std::vector<Eigen::Vector3f>& hits, const std::vector<Eigen::Vector3f>& clear_ends,
                const Eigen::Vector3f& origin);
  void flush();

  MapParams settings_;
  octomap::OcTree tree_;
  std::deque<Brick> bricks_;               ///< stable references as it grows
  FlatKeyMap<std::uint32_t> brick_index_;  ///< brick key -> its place in bricks_
  std::vector<Brick*> touched_;            ///< the bricks of this update
  Brick* last_brick_ = nullptr;
  FlatKeySet ray_cubes_;  ///< the ray voxels of this scan that cast a ray
  std::uint32_t stamp_ = 0;
  std::size_t scans_ = 0, points_ = 0;
  bool dirty_ = false;
};

/// \brief Points thinned to the first one in each voxel of edge `resolution` (voxels aligned at
/// the origin): a map's point cloud that grows with the mapped area, not with the log's length.
class VoxelPoints {
 public:
  explicit VoxelPoints(double resolution);
  /// Keeps `p` when its voxel has no point yet; returns whether it was kept.
  bool add(const Eigen::Vector3f& p);
  const std::vector<Eigen::Vector3f>& points() const { return points_; }
  std::size_t size() const { return points_.size(); }
  double resolution() const { return resolution_; }

 private:
  double resolution_;
  std::vector<Eigen::Vector3f> points_;
  FlatKeySet voxels_;
};

/// Cells around a point's own cell (per axis) whose occupancy keeps the point in a cleaned map:
/// DUFOMap's localisation-error dilation (Duberg et al. 2024, d_p = one voxel). Rays that graze a
/// surface clear its cells (the far ground, a ceiling), but not the whole 3x3x3 block around them.
constexpr int kKeepNeighbourhood = 1;

/// P(occupied | beam through the cell) of the combined removal's OctoMap (`landscape map --removal
/// combined` unless --prob-miss is given), against OctoMap's 0.4. The filter has already removed
/// what it tracked as moving; the map is there to clear what it could not track (movers seen in
/// part of the window). With 0.4 a cell hit once and passed through once stays occupied
/// (log-odds +0.85 - 0.41); with 0.25 (-1.10) one pass-through frees it, closer to DUFOMap, for
/// which one free observation suffices. The one-voxel dilation (kKeepNeighbourhood) keeps the
/// surfaces that grazing rays erode. Simulated street and hall, seeds 1, 2, 3, 7 (docs/results-3d.md):
/// AA 93.5-97.9 with 0.4, 95.2-98.5 with 0.25, SA at least 97.9; 0.2 gives the same.
constexpr double kCombinedProbMiss = 0.25;

/// Whether the cell holding `p` or one within `cells` of it along every axis is occupied.
bool occupiedNear(const octomap::OcTree& tree, const Eigen::Vector3f& p, int cells = kKeepNeighbourhood);

/// The filter + OctoMap removal (`landscape map --removal combined`): a point the filter calls
/// dynamic is removed, its ground is kept (seen only at grazing incidence far away), its other
/// static points are kept where occupiedNear.
bool keptByCombinedRemoval(const octomap::OcTree& tree, const Eigen::Vector3f& p, bool filter_dynamic,
                           bool ground);

/// \brief A 2D scan into the builder with the robot at `robot` (map frame, z = 0): returns
/// labelled static (every return when `labels` is null) are hits, no-return beams clear space up
/// to the clearing range, dynamic returns are left out. Returns the dynamic points (map frame);
/// the static ones go into `static_points` when given.
std::vector<Eigen::Vector3f> insertScan(OccupancyMapBuilder& builder, const Scan& scan, const Pose2D& robot,
                                        const std::vector<Label>* labels,
                                        VoxelPoints* static_points = nullptr);

/// The clear_ends of no-return beams for OccupancyMapBuilder::insert are placed this much beyond
/// the clearing range, so that OctoMap's max-range rule treats them as free rays only.
constexpr double kClearEndMargin = 1.01;

/// \brief The 2D projection of the tree's slice z in [z_min, z_max]: a cell is occupied when any
/// leaf of its column in the slice is occupied, free when the slice holds only free leaves,
/// unknown otherwise; values are P(occupied) of the most occupied leaf. Grid cells are the
/// tree's leaves (resolution and origin on OctoMap's key grid).
OccupancyGrid projectTo2D(const octomap::OcTree& tree, double z_min, double z_max);

/// Writes a tree as .bt (binary, most likely state) or .ot (full probabilities), atomically.
/// \throws OutputError
void writeOctree(const octomap::OcTree& tree, const std::string& path);
/// Reads .bt or .ot. \throws InputError naming the file.
std::unique_ptr<octomap::OcTree> readOctree(const std::string& path);

/// Leaf log-odds of a tree at its finest resolution (pruned leaves expanded), for comparing maps.
std::unordered_map<octomap::OcTreeKey, float, octomap::OcTreeKey::KeyHash> leafLogOdds(
    const octomap::OcTree& tree);

}  // namespace landscape
