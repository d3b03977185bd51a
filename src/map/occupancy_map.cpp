// OctoMap insertion, projection and file IO (see occupancy_map.h).
#include "landscape/map/occupancy_map.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <stdexcept>

#include "core/atomic_output.h"
#include "core/name_table.h"
#include "landscape/core/error.h"
#include "landscape/core/voxel_nodes.h"
#include "landscape/io/log_reader.h"

namespace landscape {

namespace {
const NameTable<MapInsertion> kMapInsertions = {
    {MapInsertion::Plain, "plain"}, {MapInsertion::Lazy, "lazy"}, {MapInsertion::Batched, "batched"}};
}  // namespace

std::string mapInsertionName(MapInsertion m) { return nameIn(kMapInsertions, m, "?"); }
std::vector<std::string> mapInsertionNames() { return namesIn(kMapInsertions); }
MapInsertion parseMapInsertion(const std::string& name) {
  return valueListed(kMapInsertions, name, "map insertion");
}

OccupancyMapBuilder::OccupancyMapBuilder(const MapParams& settings)
    : settings_(settings), tree_(settings.resolution) {
  if (!(settings_.resolution >= kMinMapResolution && settings_.resolution <= kMaxMapResolution))
    throw std::invalid_argument("map resolution " + std::to_string(settings_.resolution) +
                                " m is out of range (0.01 to 10 m)");
  if (settings_.ray_voxel > 0.0 && settings_.insertion != MapInsertion::Batched)
    throw std::invalid_argument("a ray voxel needs the batched insertion");
  tree_.setProbHit(settings_.prob_hit);
  tree_.setProbMiss(settings_.prob_miss);
  tree_.setClampingThresMin(settings_.clamping_min);
  tree_.setClampingThresMax(settings_.clamping_max);
  tree_.setOccupancyThres(settings_.occupancy_threshold);
}

namespace {

octomap::point3d toOcto(const Eigen::Vector3f& p) { return {p.x(), p.y(), p.z()}; }

/// The end of a no-return beam's clearing ray: clearing_range * kClearEndMargin along it, so
/// that with max range = clearing_range OctoMap casts it as free space only.
octomap::point3d clearEnd(const Eigen::Vector3f& along, const Eigen::Vector3f& origin,
                          double clearing_range) {
  const Eigen::Vector3f d = (along - origin).normalized();
  return toOcto(origin + d * static_cast<float>(clearing_range * kClearEndMargin));
}

/// \brief OcTree::computeRayKeys without the KeyRay: the keys from the origin's cell up to, not
/// including, the end's cell (Amanatides & Woo 1987, "A Faster Voxel Traversal Algorithm for Ray
/// Tracing"), visited as they come. The arithmetic is OctoMap 1.9's, step for step, so the keys
/// are the same (the tests compare the leaves with OctoMap's own insertion). False when either
/// end is outside the tree, as computeRayKeys.
template <typename Visit>
bool traverseRay(const octomap::OcTree& tree, const octomap::point3d& origin, const octomap::point3d& end,
                 Visit&& visit) {
  octomap::OcTreeKey key_origin, key_end;
  if (!tree.coordToKeyChecked(origin, key_origin) || !tree.coordToKeyChecked(end, key_end)) return false;
  if (key_origin == key_end) return true;
  visit(key_origin);
  octomap::point3d direction = end - origin;
  const float length = static_cast<float>(direction.norm());
  direction /= length;
  const double resolution = tree.getResolution();
  int step[3];
  double t_max[3], t_delta[3];
  for (unsigned i = 0; i < 3; ++i) {
    step[i] = direction(i) > 0.0 ? 1 : direction(i) < 0.0 ? -1 : 0;
    if (step[i] != 0) {
      // the cell's border in the ray's direction
      double border = tree.keyToCoord(key_origin[i]);
      border += static_cast<float>(step[i] * resolution * 0.5);
      t_max[i] = (border - origin(i)) / direction(i);
      t_delta[i] = resolution / std::fabs(direction(i));
    } else {
      t_max[i] = t_delta[i] = std::numeric_limits<double>::max();
    }
  }
  // the loop in registers: t_max per axis as three locals, the key as three ints
  double tx = t_max[0], ty = t_max[1], tz = t_max[2];
  int kx = key_origin[0], ky = key_origin[1], kz = key_origin[2];
  const int ex = key_end[0], ey = key_end[1], ez = key_end[2];
  while (true) {
    // the axis whose cell border comes first (OctoMap's tie rule)
    if (tx < ty && tx < tz) {
      kx += step[0];
      tx += t_delta[0];
    } else if (!(tx < ty) && ty < tz) {
      ky += step[1];
      ty += t_delta[1];
    } else {
      kz += step[2];
      tz += t_delta[2];
    }
    if (kx == ex && ky == ey && kz == ez) return true;
    // past the end without meeting its cell (rounding): stop, as OctoMap does
    if (std::min(std::min(tx, ty), tz) > length) return true;
    visit(octomap::OcTreeKey(static_cast<octomap::key_type>(kx), static_cast<octomap::key_type>(ky),
                             static_cast<octomap::key_type>(kz)));
  }
}

}  // namespace

void OccupancyMapBuilder::insert(const std::vector<Eigen::Vector3f>& hits,
                                 const std::vector<Eigen::Vector3f>& clear_ends,
                                 const Eigen::Vector3f& origin) {
  ++scans_;
  points_ += hits.size() + clear_ends.size();
  dirty_ = true;
  if (settings_.insertion == MapInsertion::Batched) {
    castScan(hits, clear_ends, origin);
    return;
  }
  // OctoMap's own insertion: the returns, then the no-return beams as free rays
  const bool lazy = settings_.insertion == MapInsertion::Lazy;
  const octomap::point3d o = toOcto(origin);
  octomap::Pointcloud returns;
  returns.reserve(hits.size());
  for (const auto& p : hits) returns.push_back(toOcto(p));
  tree_.insertPointCloud(returns, o, settings_.max_range, lazy, false);
  if (settings_.clearing_range > 0 && !clear_ends.empty()) {
    octomap::Pointcloud clear;
    clear.reserve(clear_ends.size());
    for (const auto& p : clear_ends) clear.push_back(clearEnd(p, origin, settings_.clearing_range));
    tree_.insertPointCloud(clear, o, settings_.clearing_range, lazy, false);
  }
}

namespace {
/// OctoMap's prune (OcTreeBaseImpl::pruneRecurs) for the `levels` levels below `node` only.
void pruneBelow(octomap::OcTree& tree, octomap::OcTreeNode* node, unsigned levels) {
  if (levels == 0 || !tree.nodeHasChildren(node)) return;
  for (unsigned i = 0; i < 8; ++i)
    if (tree.nodeChildExists(node, i)) pruneBelow(tree, tree.getNodeChild(node, i), levels - 1);
  if (tree.isNodeCollapsible(node)) tree.pruneNode(node);
}

/// Every node whose eight children are equal leaves collapsed, bottom up, the root kept. Unlike
/// OcTreeBaseImpl::prune, it does not stop at the first level with nothing to prune, which after
/// the bricks' own pruning is the lowest one.
void pruneFully(octomap::OcTree& tree) {
  octomap::OcTreeNode* root = tree.getRoot();
  if (!root || !tree.nodeHasChildren(root)) return;
  for (unsigned i = 0; i < 8; ++i)
    if (tree.nodeChildExists(root, i)) pruneBelow(tree, tree.getNodeChild(root, i), tree.getTreeDepth() - 1);
}
}  // namespace

OccupancyMapBuilder::Brick& OccupancyMapBuilder::findBrick(std::uint64_t packed) {
  const auto [index, added] = brick_index_.tryEmplace(packed, static_cast<std::uint32_t>(bricks_.size()));
  if (added) bricks_.emplace_back().key = packed;
  last_brick_ = &bricks_[*index];
  return *last_brick_;
}

void OccupancyMapBuilder::castRay(const octomap::point3d& origin, const octomap::point3d& end) {
  traverseRay(tree_, origin, end, [this](const octomap::OcTreeKey& key) { touch(key, false); });
}

void OccupancyMapBuilder::apply(float& log_odds, float update) const {
  // OccupancyOcTreeBase::updateNode: no change once clamped in the update's direction ...
  if ((update >= 0 && log_odds >= tree_.getClampingThresMaxLog()) ||
      (update <= 0 && log_odds <= tree_.getClampingThresMinLog()))
    return;
  // ... updateNodeLogOdds: add, then clamp
  log_odds += update;
  if (log_odds < tree_.getClampingThresMinLog()) log_odds = tree_.getClampingThresMinLog();
  if (log_odds > tree_.getClampingThresMaxLog()) log_odds = tree_.getClampingThresMaxLog();
}

void OccupancyMapBuilder::applyTouched() {
  const float hit = tree_.getProbHitLog(), miss = tree_.getProbMissLog();
  for (Brick* brick : touched_) {
    Brick& b = *brick;
    for (std::size_t w = 0; w < b.free.size(); ++w) {
      const std::uint64_t any = b.free[w] | b.occupied[w];
      b.known[w] |= any;
      for (std::uint64_t bits = any; bits; bits &= bits - 1) {
        const unsigned bit = static_cast<unsigned>(__builtin_ctzll(bits));
        apply(b.log_odds[w * 64 + bit], (b.occupied[w] >> bit) & 1 ? hit : miss);
      }
      b.free[w] = b.occupied[w] = 0;
    }
  }
  touched_.clear();
}

void OccupancyMapBuilder::castScan(const std::vector<Eigen::Vector3f>& hits,
                                   const std::vector<Eigen::Vector3f>& clear_ends,
                                   const Eigen::Vector3f& origin) {
  const octomap::point3d o = toOcto(origin);
  // the returns: the key sets of OcTree::computeUpdate (free along the ray, occupied at its end)
  ++stamp_;
  // with a ray voxel, the rays of the first return of each cube only (every return is a hit)
  ray_cubes_.clear();
  auto castsRay = [this](const Eigen::Vector3f& h) {
    return !(settings_.ray_voxel > 0.0) || ray_cubes_.insert(voxelKey(h, settings_.ray_voxel));
  };
  for (const auto& h : hits) {
    const octomap::point3d p = toOcto(h);
    if (settings_.max_range < 0.0 || (p - o).norm() <= settings_.max_range) {
      if (castsRay(h)) castRay(o, p);
      octomap::OcTreeKey key;
      if (tree_.coordToKeyChecked(p, key)) touch(key, true);
    } else if (castsRay(h)) {
      const octomap::point3d end = o + (p - o).normalized() * static_cast<float>(settings_.max_range);
      castRay(o, end);
    }
  }
  applyTouched();
  // the no-return beams: free rays to the clearing range
  if (settings_.clearing_range <= 0 || clear_ends.empty()) return;
  ++stamp_;
  for (const auto& c : clear_ends) {
    const octomap::point3d p = clearEnd(c, origin, settings_.clearing_range);
    const octomap::point3d end = o + (p - o).normalized() * static_cast<float>(settings_.clearing_range);
    castRay(o, end);
  }
  applyTouched();
}

void OccupancyMapBuilder::flush() {
  if (settings_.insertion == MapInsertion::Batched) {
    constexpr unsigned m = (1u << kBrickBits) - 1;
    brick_index_.clear();
    last_brick_ = nullptr;
    // brick by brick, each pruned and freed once in the tree: the unpruned tree and the bricks
    // together were the run's peak (street, 30 frames: 197 MB of nodes + 65 MB of bricks)
    for (; !bricks_.empty(); bricks_.pop_front()) {
      const Brick& b = bricks_.front();
      const unsigned x0 = (b.key & 0xFFFF) << kBrickBits, y0 = ((b.key >> 16) & 0xFFFF) << kBrickBits,
                     z0 = ((b.key >> 32) & 0xFFFF) << kBrickBits;
      for (unsigned cell = 0; cell < kBrickCells; ++cell) {
        if (!((b.known[cell >> 6] >> (cell & 63)) & 1)) continue;
        const octomap::OcTreeKey key(static_cast<octomap::key_type>(x0 | (cell & m)),
                                     static_cast<octomap::key_type>(y0 | ((cell >> kBrickBits) & m)),
                                     static_cast<octomap::key_type>(z0 | (cell >> (2 * kBrickBits))));
        tree_.setNodeValue(key, b.log_odds[cell], true);
      }
      const octomap::OcTreeKey corner(static_cast<octomap::key_type>(x0), static_cast<octomap::key_type>(y0),
                                      static_cast<octomap::key_type>(z0));
      if (octomap::OcTreeNode* node = tree_.search(corner, tree_.getTreeDepth() - kBrickBits))
        pruneBelow(tree_, node, kBrickBits);
    }
  }
  if (settings_.insertion != MapInsertion::Plain) tree_.updateInnerOccupancy();
  pruneFully(tree_);
}

octomap::OcTree& OccupancyMapBuilder::tree() {
  if (dirty_) {
    flush();
    dirty_ = false;
  }
  return tree_;
}

VoxelPoints::VoxelPoints(double resolution) : resolution_(resolution) {
  if (!(resolution > 0)) throw std::invalid_argument("VoxelPoints: resolution must be positive");
}

bool VoxelPoints::add(const Eigen::Vector3f& p) {
  if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) return false;
  if (!voxels_.insert(voxelKey(p, resolution_))) return false;
  points_.push_back(p);
  return true;
}

bool occupiedNear(const octomap::OcTree& tree, const Eigen::Vector3f& p, int cells) {
  octomap::OcTreeKey centre;
  if (!tree.coordToKeyChecked(octomap::point3d(p.x(), p.y(), p.z()), centre)) return false;
  auto occupied = [&](const octomap::OcTreeKey& key) {
    const octomap::OcTreeNode* node = tree.search(key);
    return node && tree.isNodeOccupied(node);
  };
  if (occupied(centre)) return true;  // most kept points: one lookup
  for (int dx = -cells; dx <= cells; ++dx)
    for (int dy = -cells; dy <= cells; ++dy)
      for (int dz = -cells; dz <= cells; ++dz) {
        const octomap::OcTreeKey key(static_cast<octomap::key_type>(centre[0] + dx),
                                     static_cast<octomap::key_type>(centre[1] + dy),
                                     static_cast<octomap::key_type>(centre[2] + dz));
        if ((dx || dy || dz) && occupied(key)) return true;
      }
  return false;
}

bool keptByCombinedRemoval(const octomap::OcTree& tree, const Eigen::Vector3f& p, bool filter_dynamic,
                           bool ground) {
  return !filter_dynamic && (ground || occupiedNear(tree, p));
}

std::vector<Eigen::Vector3f> insertScan(OccupancyMapBuilder& builder, const Scan& scan, const Pose2D& robot,
                                        const std::vector<Label>* labels, VoxelPoints* static_points) {
  const Pose2D sensor = compose(robot, between(scan.odometry, scan.sensor));
  const double c = std::cos(sensor.theta), s = std::sin(sensor.theta);
  std::vector<Eigen::Vector3f> hits, clear, dynamic;
  hits.reserve(scan.size());
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const double a = scan.angle(i);
    const double r = scan.hit[i] ? scan.ranges[i] : 1.0;  // a no-return beam: its direction only
    const double lx = r * std::cos(a), ly = r * std::sin(a);
    const Eigen::Vector3f p(static_cast<float>(sensor.x + c * lx - s * ly),
                            static_cast<float>(sensor.y + s * lx + c * ly), 0.0f);
    const Label l = labels ? (*labels)[i] : (scan.hit[i] ? Label::Static : Label::Invalid);
    if (!scan.hit[i] || l == Label::Invalid) {
      if (!scan.hit[i]) clear.push_back(p);
    } else if (l == Label::Dynamic) {
      dynamic.push_back(p);
    } else {
      hits.push_back(p);
    }
  }
  builder.insert(hits, clear,
                 Eigen::Vector3f(static_cast<float>(sensor.x), static_cast<float>(sensor.y), 0.0f));
  if (static_points)
    for (const auto& p : hits) static_points->add(p);
  return dynamic;
}

OccupancyGrid projectTo2D(const octomap::OcTree& tree, double z_min, double z_max) {
  const double res = tree.getResolution();
  double min_x, min_y, min_z, max_x, max_y, max_z;
  tree.getMetricMin(min_x, min_y, min_z);
  tree.getMetricMax(max_x, max_y, max_z);
  if (tree.size() == 0 || !(max_x > min_x)) return OccupancyGrid(1, 1, res, Eigen::Vector2d::Zero());
  // cells on OctoMap's key grid: boundaries at multiples of the resolution
  const Eigen::Vector2d origin(std::floor(min_x / res + 1e-6) * res, std::floor(min_y / res + 1e-6) * res);
  const int width = static_cast<int>(std::ceil((max_x - origin.x()) / res - 1e-6));
  const int height = static_cast<int>(std::ceil((max_y - origin.y()) / res - 1e-6));
  OccupancyGrid grid(std::max(1, width), std::max(1, height), res, origin);
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const double half = it.getSize() / 2.0;
    if (it.getZ() + half <= z_min || it.getZ() - half > z_max) continue;
    const float p = static_cast<float>(it->getOccupancy());
    const int c0 = static_cast<int>(std::floor((it.getX() - half - origin.x()) / res + 0.5));
    const int r0 = static_cast<int>(std::floor((it.getY() - half - origin.y()) / res + 0.5));
    const int n = static_cast<int>(std::lround(it.getSize() / res));
    for (int r = r0; r < r0 + n; ++r)
      for (int c = c0; c < c0 + n; ++c)
        if (grid.inside(c, r)) grid.at(c, r) = std::max(grid.at(c, r), p);  // unknown is -1
  }
  return grid;
}

namespace {
/// Keeps standard error quiet while it lives: Debian's OctoMap is built with its debug output on
/// and prints "Writing N nodes to output stream... done." there on every write.
class QuietStderr {
 public:
  QuietStderr() {
    std::fflush(stderr);
    std::cerr.flush();
    saved_ = ::dup(STDERR_FILENO);
    const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (saved_ >= 0 && null >= 0) ::dup2(null, STDERR_FILENO);
    if (null >= 0) ::close(null);
  }
  ~QuietStderr() {
    std::fflush(stderr);
    std::cerr.flush();
    if (saved_ >= 0) {
      ::dup2(saved_, STDERR_FILENO);
      ::close(saved_);
    }
  }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  int saved_ = -1;
};
}  // namespace

void RangeSurvey::add(const Scan& scan) {
  if (scan.range_max > 0.0f && std::isfinite(scan.range_max))
    sensor_max_ = std::max(sensor_max_, static_cast<double>(scan.range_max));
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (!scan.hasReturn(i) || !(scan.ranges[i] > 0.0f) || !std::isfinite(scan.ranges[i])) continue;
    const auto bin =
        static_cast<std::size_t>(std::min<double>(scan.ranges[i], kMaxLaserRange) / kRangeSurveyBin);
    if (bin >= bins_.size()) bins_.resize(bin + 1, 0);
    ++bins_[bin];
    ++returns_;
  }
}

double RangeSurvey::maxRange() const {
  if (returns_ == 0) return -1.0;
  const auto keep = static_cast<std::size_t>(std::ceil(kMaxRangeQuantile * static_cast<double>(returns_)));
  std::size_t seen = 0, bin = 0;
  for (; bin < bins_.size(); ++bin) {
    seen += bins_[bin];
    if (seen >= keep) break;
  }
  const double observed = static_cast<double>(bin + 1) * kRangeSurveyBin;
  return sensor_max_ > 0.0 ? std::min(observed, sensor_max_) : observed;
}

void writeOctree(const octomap::OcTree& tree, const std::string& path) {
  AtomicFile file(path);
  {
    std::ofstream out(file.temporaryPath(), std::ios::binary);
    const bool binary = path.size() >= 3 && path.compare(path.size() - 3, 3, ".bt") == 0;
    bool ok = false;
    {
      const QuietStderr quiet;
      ok = binary ? tree.writeBinaryConst(out) : tree.write(out);
    }
    out.flush();
    if (!ok || !out) throw OutputError(path, "write failed (disk full?)");
  }
  file.commit();
}

std::unique_ptr<octomap::OcTree> readOctree(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open the octree file");
  const bool binary = path.size() >= 3 && path.compare(path.size() - 3, 3, ".bt") == 0;
  if (binary) {
    auto tree = std::make_unique<octomap::OcTree>(0.1);
    if (!tree->readBinary(in)) throw InputError(path, 0, "not a binary OctoMap (.bt) file");
    return tree;
  }
  std::unique_ptr<octomap::AbstractOcTree> any(octomap::AbstractOcTree::read(in));
  auto* tree = dynamic_cast<octomap::OcTree*>(any.get());
  if (!tree) throw InputError(path, 0, "not an OctoMap OcTree (.ot) file");
  any.release();
  return std::unique_ptr<octomap::OcTree>(tree);
}

std::unordered_map<octomap::OcTreeKey, float, octomap::OcTreeKey::KeyHash> leafLogOdds(
    const octomap::OcTree& tree) {
  std::unordered_map<octomap::OcTreeKey, float, octomap::OcTreeKey::KeyHash> out;
  const unsigned depth = tree.getTreeDepth();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    // a leaf at depth d stands for 2^(depth - d) finest keys along each axis
    const octomap::OcTreeKey k = it.getKey();
    const unsigned span = 1u << (depth - it.getDepth());
    const unsigned mask = ~(span - 1u);
    for (unsigned x = 0; x < span; ++x)
      for (unsigned y = 0; y < span; ++y)
        for (unsigned z = 0; z < span; ++z)
          out[octomap::OcTreeKey(static_cast<octomap::key_type>((k[0] & mask) + x),
                                 static_cast<octomap::key_type>((k[1] & mask) + y),
                                 static_cast<octomap::key_type>((k[2] & mask) + z))] = it->getLogOdds();
  }
  return out;
}

}  // namespace landscape
