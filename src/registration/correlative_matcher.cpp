// Correlative scan matching with branch and bound (see correlative_matcher.h).
#include "landscape/registration/correlative_matcher.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace landscape {

namespace {

/// One node of the search: a rotation, a pyramid level and the lowest offset of the block of
/// 2^level x 2^level translations it stands for.
struct Candidate {
  int rotation, level, ox, oy;
  double score;
};

}  // namespace

CorrelativeMatcher::CorrelativeMatcher(const std::vector<Eigen::Vector3f>& target,
                                       const CorrelativeParams& settings, double margin)
    : settings_(settings) {
  const double res = settings_.resolution;
  double min_x = std::numeric_limits<double>::max(), min_y = min_x, max_x = -min_x, max_y = -min_x;
  for (const auto& p : target) {
    min_x = std::min(min_x, double(p.x()));
    min_y = std::min(min_y, double(p.y()));
    max_x = std::max(max_x, double(p.x()));
    max_y = std::max(max_y, double(p.y()));
  }
  if (target.empty()) min_x = min_y = max_x = max_y = 0.0;
  origin_x_ = min_x - margin;
  origin_y_ = min_y - margin;
  width_ = static_cast<int>(std::ceil((max_x - min_x + 2 * margin) / res)) + 1;
  height_ = static_cast<int>(std::ceil((max_y - min_y + 2 * margin) / res)) + 1;
  window_cells_ = static_cast<int>(std::ceil(settings_.linear_window / res));
  // enough levels for one top-level block to cover the whole window, at most 2^7 cells a side
  while (levels_ < 8 && (1 << (levels_ - 1)) < 2 * window_cells_ + 1) ++levels_;

  // level 0: L = exp(-d^2 / (2 sigma^2)), d to the nearest target point, stamped to 3 sigma
  std::vector<float> field(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_), 0.0f);
  const int reach = static_cast<int>(std::ceil(3.0 * settings_.sigma / res));
  const double inv2s2 = 1.0 / (2.0 * settings_.sigma * settings_.sigma);
  for (const auto& p : target) {
    const double fx = (p.x() - origin_x_) / res, fy = (p.y() - origin_y_) / res;
    const int cx = static_cast<int>(std::floor(fx)), cy = static_cast<int>(std::floor(fy));
    for (int y = std::max(0, cy - reach); y <= std::min(height_ - 1, cy + reach); ++y) {
      for (int x = std::max(0, cx - reach); x <= std::min(width_ - 1, cx + reach); ++x) {
        // distance from the cell's centre to the point
        const double dx = (x + 0.5 - fx) * res, dy = (y + 0.5 - fy) * res;
        const auto l = static_cast<float>(std::exp(-(dx * dx + dy * dy) * inv2s2));
        float& cell = field[static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
                            static_cast<std::size_t>(x)];
        cell = std::max(cell, l);
      }
    }
  }
  pyramid_.push_back(std::move(field));
  // level h covers x in [-(2^h - 1), width - 1]: P_h(x, y) = max of P_{h-1} at (x, y), (x + s, y),
  // (x, y + s), (x + s, y + s) with s = 2^(h-1), i.e. the max of level 0 over [x, x + 2^h)^2
  for (int h = 1; h < levels_; ++h) {
    const int pad = (1 << h) - 1, s = 1 << (h - 1);
    const int w = width_ + pad, hh = height_ + pad;
    std::vector<float> level(static_cast<std::size_t>(w) * static_cast<std::size_t>(hh));
    for (int y = -pad; y < height_; ++y)
      for (int x = -pad; x < width_; ++x)
        level[static_cast<std::size_t>(y + pad) * static_cast<std::size_t>(w) +
              static_cast<std::size_t>(x + pad)] =
            std::max(std::max(at(h - 1, x, y), at(h - 1, x + s, y)),
                     std::max(at(h - 1, x, y + s), at(h - 1, x + s, y + s)));
    pyramid_.push_back(std::move(level));
  }
}

float CorrelativeMatcher::at(int h, int x, int y) const {
  const int pad = (1 << h) - 1;
  const int ix = x + pad, iy = y + pad;
  const int w = width_ + pad;
  if (ix < 0 || iy < 0 || ix >= w || iy >= height_ + pad) return 0.0f;
  return pyramid_[static_cast<std::size_t>(h)]
                 [static_cast<std::size_t>(iy) * static_cast<std::size_t>(w) + static_cast<std::size_t>(ix)];
}

double CorrelativeMatcher::likelihood(double x, double y) const {
  return at(0, static_cast<int>(std::floor((x - origin_x_) / settings_.resolution)),
            static_cast<int>(std::floor((y - origin_y_) / settings_.resolution)));
}

std::vector<CorrelativeMatcher::Rotated> CorrelativeMatcher::rotations(
    const std::vector<Eigen::Vector3f>& scan, const Pose2D& start) const {
  std::vector<Eigen::Vector2d> pts;
  double max_r = 0.0;
  for (const auto& p : scan) {
    const double r = std::hypot(p.x(), p.y());
    if (r > settings_.max_range || !std::isfinite(r)) continue;
    pts.emplace_back(p.x(), p.y());
    max_r = std::max(max_r, r);
  }
  std::vector<Rotated> out;
  if (pts.empty()) return out;
  // the rotation step that moves the farthest point by about one cell (Olson 2009, Eq. 6 of Hess 2016)
  const double res = settings_.resolution;
  const double step = max_r > res ? std::acos(std::max(-1.0, 1.0 - res * res / (2.0 * max_r * max_r)))
                                  : settings_.angular_window;
  const int n = step > 0 ? static_cast<int>(std::ceil(settings_.angular_window / step)) : 0;
  for (int k = -n; k <= n; ++k) {
    Rotated r;
    r.dtheta = k * step;
    const double c = std::cos(start.theta + r.dtheta), s = std::sin(start.theta + r.dtheta);
    r.cells.reserve(pts.size());
    for (const auto& p : pts) {
      const double x = c * p.x() - s * p.y() + start.x, y = s * p.x() + c * p.y() + start.y;
      r.cells.emplace_back(static_cast<int>(std::floor((x - origin_x_) / res)),
                           static_cast<int>(std::floor((y - origin_y_) / res)));
    }
    r.min_cell = r.max_cell = r.cells.front();
    for (const auto& c : r.cells) {
      r.min_cell = r.min_cell.cwiseMin(c);
      r.max_cell = r.max_cell.cwiseMax(c);
    }
    out.push_back(std::move(r));
  }
  return out;
}

double CorrelativeMatcher::prior(int h, int ox, int oy, double dtheta) const {
  double exponent = 0.0;
  if (settings_.translation_sigma > 0) {
    // the block's offset nearest to zero in each axis
    const int last = (1 << h) - 1;
    const int nx = (ox > 0) ? ox : (ox + last < 0 ? ox + last : 0);
    const int ny = (oy > 0) ? oy : (oy + last < 0 ? oy + last : 0);
    const double d2 = (double(nx) * nx + double(ny) * ny) * settings_.resolution * settings_.resolution;
    exponent += d2 / (2.0 * settings_.translation_sigma * settings_.translation_sigma);
  }
  if (settings_.rotation_sigma > 0)
    exponent += dtheta * dtheta / (2.0 * settings_.rotation_sigma * settings_.rotation_sigma);
  return std::exp(-exponent);
}

double CorrelativeMatcher::score(const Rotated& r, int h, int ox, int oy) const {
  double sum = 0.0;
  const int pad = (1 << h) - 1, w = width_ + pad;
  const bool inside = r.min_cell.x() + ox + pad >= 0 && r.min_cell.y() + oy + pad >= 0 &&
                      r.max_cell.x() + ox < width_ && r.max_cell.y() + oy < height_;
  if (inside) {
    // every cell on the level: no bounds to check (the same sum as at() gives)
    const float* level =
        pyramid_[static_cast<std::size_t>(h)].data() + (oy + pad) * static_cast<std::ptrdiff_t>(w) + ox + pad;
    for (const auto& c : r.cells) sum += level[c.y() * static_cast<std::ptrdiff_t>(w) + c.x()];
  } else {
    for (const auto& c : r.cells) sum += at(h, c.x() + ox, c.y() + oy);
  }
  return sum / static_cast<double>(r.cells.size()) * prior(h, ox, oy, r.dtheta);
}

CorrelativeResult CorrelativeMatcher::matchExhaustive(const std::vector<Eigen::Vector3f>& scan,
                                                      const Pose2D& start) const {
  CorrelativeResult best;
  best.score = settings_.min_score;
  const auto rots = rotations(scan, start);
  for (const auto& r : rots) {
    for (int oy = -window_cells_; oy <= window_cells_; ++oy) {
      for (int ox = -window_cells_; ox <= window_cells_; ++ox) {
        ++best.evaluated;
        const double s = score(r, 0, ox, oy);
        if (s > best.score || (!best.found && s >= best.score)) {
          best.score = s;
          best.found = true;
          best.pose = {start.x + ox * settings_.resolution, start.y + oy * settings_.resolution,
                       normalizeAngle(start.theta + r.dtheta)};
        }
      }
    }
  }
  return best;
}

CorrelativeResult CorrelativeMatcher::match(const std::vector<Eigen::Vector3f>& scan,
                                            const Pose2D& start) const {
  CorrelativeResult best;
  best.score = settings_.min_score;
  const auto rots = rotations(scan, start);
  const int top = levels_ - 1, W = window_cells_;
  // top level: blocks of 2^top offsets covering [-W, W]^2 for every rotation, best first
  std::vector<Candidate> frontier;
  for (int k = 0; k < static_cast<int>(rots.size()); ++k)
    for (int oy = -W; oy <= W; oy += 1 << top)
      for (int ox = -W; ox <= W; ox += 1 << top)
        frontier.push_back({k, top, ox, oy, score(rots[static_cast<std::size_t>(k)], top, ox, oy)});
  best.evaluated = frontier.size();
  auto by_score = [](const Candidate& a, const Candidate& b) { return a.score > b.score; };
  std::sort(frontier.begin(), frontier.end(), by_score);
  // depth first, best child first; a block whose bound cannot beat the best leaf is pruned
  std::vector<std::vector<Candidate>> stack{frontier};
  std::vector<std::size_t> next{0};
  while (!stack.empty()) {
    auto& level = stack.back();
    std::size_t& i = next.back();
    if (i >= level.size() || level[i].score < best.score || (best.found && level[i].score == best.score)) {
      stack.pop_back();
      next.pop_back();
      continue;
    }
    const Candidate c = level[i++];
    if (c.level == 0) {
      best.score = c.score;
      best.found = true;
      best.pose = {start.x + c.ox * settings_.resolution, start.y + c.oy * settings_.resolution,
                   normalizeAngle(start.theta + rots[static_cast<std::size_t>(c.rotation)].dtheta)};
      continue;
    }
    const int h = c.level - 1, s = 1 << h;
    std::vector<Candidate> children;
    for (int dy : {0, s})
      for (int dx : {0, s}) {
        const int ox = c.ox + dx, oy = c.oy + dy;
        if (ox > W || oy > W) continue;
        children.push_back(
            {c.rotation, h, ox, oy, score(rots[static_cast<std::size_t>(c.rotation)], h, ox, oy)});
      }
    best.evaluated += children.size();
    std::sort(children.begin(), children.end(), by_score);
    stack.push_back(std::move(children));
    next.push_back(0);
  }
  return best;
}

}  // namespace landscape
