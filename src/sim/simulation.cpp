// The 2D simulator: worlds, paths, people on two legs, ray casting, odometry drift.
#include "landscape/sim/simulation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <random>
#include <stdexcept>

#include "landscape/core/error.h"

namespace landscape::sim {
namespace {

using Vec2 = Eigen::Vector2d;

// ---- worlds -------------------------------------------------------------------------------
constexpr double kWallThickness = 0.15;
constexpr double kRobotClearance = 0.45;   // m from the robot centre to any wall
constexpr double kPersonClearance = 0.30;  // m from a person's centre to any wall
constexpr double kLegSpread = 0.10;        // m from the body centre to each leg, sideways
constexpr double kStepAmplitude = 0.25;    // m a leg swings ahead of / behind the body
constexpr double kStrideLength = 1.3;      // m walked per gait cycle
constexpr double kMaxWalkerRoute = 60.0;   // m of route planned per walker (walked back and forth)
constexpr double kRobotFootprint = 0.35;   // m; people never overlap the robot: legs closer are hidden

/// A world under construction: a grid of blocked cells plus places worth driving to.
struct World {
  OccupancyGrid grid;  // world frame; 1 = wall, 0 = free, unknown where `unknown`
  std::vector<std::uint8_t> blocked;
  std::vector<std::uint8_t> unknown;  // cells of unknown state (outside the Wean map's survey)
  std::vector<float> clearance;       // m to the nearest blocked cell
  std::vector<Vec2> destinations;     // candidate robot waypoints
  std::vector<Vec2> fixed_route;      // a route to follow instead of random waypoints (loop)

  bool isBlocked(int col, int row) const {
    return !grid.inside(col, row) || blocked[static_cast<std::size_t>(row) * grid.width + col] != 0;
  }
  float clearanceAt(const Vec2& p) const {
    const Eigen::Vector2i c = grid.cellOf(p);
    if (!grid.inside(c.x(), c.y())) return 0.0f;
    return clearance[static_cast<std::size_t>(c.y()) * grid.width + c.x()];
  }
  void fillRect(double x0, double y0, double x1, double y1, std::uint8_t value) {
    const Eigen::Vector2i a = grid.cellOf({std::min(x0, x1), std::min(y0, y1)});
    const Eigen::Vector2i b = grid.cellOf({std::max(x0, x1) - 1e-9, std::max(y0, y1) - 1e-9});
    for (int row = std::max(0, a.y()); row <= std::min(grid.height - 1, b.y()); ++row)
      for (int col = std::max(0, a.x()); col <= std::min(grid.width - 1, b.x()); ++col)
        blocked[static_cast<std::size_t>(row) * grid.width + col] = value;
  }
  void wall(double x0, double y0, double x1, double y1) { fillRect(x0, y0, x1, y1, 1); }
};

World emptyWorld(double width_m, double height_m, double resolution) {
  World w;
  const int width = static_cast<int>(std::lround(width_m / resolution));
  const int height = static_cast<int>(std::lround(height_m / resolution));
  w.grid = OccupancyGrid(width, height, resolution, Vec2::Zero(), 0.0f);
  w.blocked.assign(w.grid.cells.size(), 0);
  // outer walls
  const double t = kWallThickness;
  w.wall(0, 0, width_m, t);
  w.wall(0, height_m - t, width_m, height_m);
  w.wall(0, 0, t, height_m);
  w.wall(width_m - t, 0, width_m, height_m);
  return w;
}

/// Offices on both sides of a corridor, with doors and desks.
World officeWorld(std::mt19937_64& rng) {
  const double W = 30.0, H = 16.0, t = kWallThickness, y_lo = 6.8, y_hi = 9.2, room = 5.0;
  World w = emptyWorld(W, H, 0.05);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  w.wall(0, y_lo - t, W, y_lo);
  w.wall(0, y_hi, W, y_hi + t);
  for (double x = room; x < W - 1e-6; x += room) {
    w.wall(x - t / 2, 0, x + t / 2, y_lo);
    w.wall(x - t / 2, y_hi, x + t / 2, H);
  }
  for (double x0 = 0; x0 < W - 1e-6; x0 += room) {
    for (int side = 0; side < 2; ++side) {
      const double door = x0 + 1.2 + u(rng) * (room - 2.4);  // 1 m doors
      if (side == 0)
        w.fillRect(door - 0.5, y_lo - t - 0.01, door + 0.5, y_lo + 0.01, 0);
      else
        w.fillRect(door - 0.5, y_hi - 0.01, door + 0.5, y_hi + t + 0.01, 0);
      // a desk against the far wall, and a cupboard
      const double desk_x = x0 + 0.6 + u(rng) * (room - 2.6);
      if (side == 0)
        w.wall(desk_x, 0.4, desk_x + 1.4, 1.1);
      else
        w.wall(desk_x, H - 1.1, desk_x + 1.4, H - 0.4);
      const double cup_y = side == 0 ? 2.5 + u(rng) * 2.0 : H - 4.5 + u(rng) * 2.0;
      w.wall(x0 + t, cup_y, x0 + t + 0.5, cup_y + 0.9);
      w.destinations.push_back({x0 + room / 2, side == 0 ? 3.2 : H - 3.2});
    }
  }
  w.destinations.push_back({1.2, (y_lo + y_hi) / 2});
  w.destinations.push_back({W - 1.2, (y_lo + y_hi) / 2});
  w.destinations.push_back({W / 2, (y_lo + y_hi) / 2});
  return w;
}

/// An open hall with a grid of pillars and a few benches.
World hallWorld(std::mt19937_64& rng) {
  const double W = 30.0, H = 20.0;
  World w = emptyWorld(W, H, 0.05);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (double x = 5.0; x < W - 1; x += 5.0)
    for (double y = 5.0; y < H - 1; y += 5.0) w.wall(x - 0.3, y - 0.3, x + 0.3, y + 0.3);
  for (int i = 0; i < 4; ++i) {
    const double x = 3.0 + u(rng) * (W - 8.0), y = 2.0 + u(rng) * (H - 4.0);
    w.wall(x, y, x + 1.8, y + 0.45);
  }
  for (double x = 2.5; x < W; x += 5.0)
    for (double y = 2.5; y < H; y += 5.0) w.destinations.push_back({x, y});
  return w;
}

/// A rectangular loop corridor with niches and pilasters so scans have features.
World loopWorld(std::mt19937_64& rng) {
  const double W = 40.0, H = 24.0, inner = 2.75;
  World w = emptyWorld(W, H, 0.05);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  w.wall(inner, inner, W - inner, H - inner);
  // niches (door recesses) in the inner block, pilasters on the outer wall
  for (double x = inner + 2.0; x < W - inner - 2.0; x += 4.0 + 2.0 * u(rng)) {
    w.fillRect(x, inner - 0.01, x + 1.0, inner + 0.4, 0);
    w.fillRect(x + 1.5, H - inner - 0.4, x + 2.5, H - inner + 0.01, 0);
    w.wall(x + 0.8, kWallThickness, x + 1.1, kWallThickness + 0.3);
    w.wall(x + 2.0, H - kWallThickness - 0.3, x + 2.3, H - kWallThickness);
  }
  for (double y = inner + 2.0; y < H - inner - 2.0; y += 4.0 + 2.0 * u(rng)) {
    w.fillRect(inner - 0.01 - 0.0, y, inner + 0.4, y + 1.0, 0);
    w.fillRect(W - inner - 0.4, y + 1.0, W - inner + 0.01, y + 2.0, 0);
    w.wall(kWallThickness, y + 0.5, kWallThickness + 0.3, y + 0.8);
    w.wall(W - kWallThickness - 0.3, y + 1.5, W - kWallThickness, y + 1.8);
  }
  const double c = inner / 2.0 + kWallThickness / 2.0;  // corridor centre line
  w.fixed_route = {{c + 6.0, c}, {W - c, c}, {W - c, H - c}, {c, H - c}, {c, c}};
  return w;
}

World weanWorld(const std::string& path) {
  if (path.empty())
    throw std::invalid_argument("the wean world needs --wean-map PATH (wean.dat or wean.dat.gz)");
  World w;
  OccupancyGrid map = readWeanMap(path);
  w.grid = OccupancyGrid(map.width, map.height, map.resolution, map.origin, 0.0f);
  w.blocked.resize(map.cells.size());
  w.unknown.resize(map.cells.size());
  for (std::size_t i = 0; i < map.cells.size(); ++i) {
    w.unknown[i] = map.cells[i] < 0.0f ? 1 : 0;
    w.blocked[i] = (w.unknown[i] || map.cells[i] >= 0.5f) ? 1 : 0;  // rays stop at unknown too
  }
  return w;
}

/// Clearance of every cell to the nearest wall (metres); also fills the grid with 1 / 0.
void computeClearance(World& w) {
  for (std::size_t i = 0; i < w.blocked.size(); ++i) w.grid.cells[i] = w.blocked[i] ? 1.0f : 0.0f;
  w.clearance = distanceTransform(w.grid, [](float v) { return v >= 0.5f; });
  for (std::size_t i = 0; i < w.unknown.size(); ++i)
    if (w.unknown[i]) w.grid.cells[i] = OccupancyGrid::kUnknown;
}

// ---- paths --------------------------------------------------------------------------------
/// A polyline parameterised by arc length.
struct Polyline {
  std::vector<Vec2> points;
  std::vector<double> s;  // cumulative length at each point

  void append(const Vec2& p) {
    if (!points.empty() && (p - points.back()).norm() < 1e-9) return;
    s.push_back(points.empty() ? 0.0 : s.back() + (p - points.back()).norm());
    points.push_back(p);
  }
  double length() const { return s.empty() ? 0.0 : s.back(); }
  Vec2 at(double t) const {
    if (points.size() == 1 || t <= 0.0) return points.front();
    if (t >= length()) return points.back();
    const auto it = std::upper_bound(s.begin(), s.end(), t);
    const std::size_t i = static_cast<std::size_t>(it - s.begin());
    const double f = (t - s[i - 1]) / (s[i] - s[i - 1]);
    return points[i - 1] + f * (points[i] - points[i - 1]);
  }
  /// Unit direction at arc length t, from a chord of +-h.
  Vec2 direction(double t, double h = 0.15) const {
    Vec2 d = at(std::min(t + h, length())) - at(std::max(t - h, 0.0));
    if (d.norm() < 1e-9) d = points.size() > 1 ? points[1] - points[0] : Vec2(1, 0);
    return d.normalized();
  }
};

bool segmentClear(const World& w, const Vec2& a, const Vec2& b, double clearance) {
  const double step = w.grid.resolution * 0.5;
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
  for (int i = 0; i <= n; ++i)
    if (w.clearanceAt(a + (b - a) * (static_cast<double>(i) / n)) < clearance) return false;
  return true;
}

/// A* on the grid (8-connected) through cells with at least `clearance`, preferring the middle of
/// corridors (cost grows near walls). Empty when there is no path.
std::vector<Vec2> planGrid(const World& w, const Vec2& from, const Vec2& to, double clearance) {
  const int W = w.grid.width, H = w.grid.height;
  const Eigen::Vector2i a = w.grid.cellOf(from), b = w.grid.cellOf(to);
  auto ok = [&](int c, int r) {
    return w.grid.inside(c, r) && w.clearance[static_cast<std::size_t>(r) * W + c] >= clearance;
  };
  if (!ok(a.x(), a.y()) || !ok(b.x(), b.y())) return {};
  const std::size_t n = static_cast<std::size_t>(W) * H;
  std::vector<float> g(n, std::numeric_limits<float>::max());
  std::vector<std::int32_t> parent(n, -1);
  using Item = std::pair<float, std::int32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  auto id = [W](int c, int r) { return static_cast<std::int32_t>(r * W + c); };
  auto heuristic = [&](int c, int r) { return static_cast<float>(std::hypot(c - b.x(), r - b.y())); };
  g[id(a.x(), a.y())] = 0.0f;
  open.push({heuristic(a.x(), a.y()), id(a.x(), a.y())});
  const int dc[8] = {1, -1, 0, 0, 1, 1, -1, -1}, dr[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  const double comfortable = 1.0;  // m of clearance beyond which there is no extra cost
  while (!open.empty()) {
    const auto [f, cur] = open.top();
    open.pop();
    const int c = cur % W, r = cur / W;
    if (c == b.x() && r == b.y()) break;
    if (f - heuristic(c, r) > g[cur] + 1e-3f) continue;  // stale entry
    for (int k = 0; k < 8; ++k) {
      const int nc = c + dc[k], nr = r + dr[k];
      if (!ok(nc, nr)) continue;
      const double near_wall =
          std::max(0.0, comfortable - w.clearance[static_cast<std::size_t>(nr) * W + nc]);
      const float step = static_cast<float>((k < 4 ? 1.0 : std::sqrt(2.0)) * (1.0 + 3.0 * near_wall));
      const std::int32_t next = id(nc, nr);
      if (g[cur] + step < g[next]) {
        g[next] = g[cur] + step;
        parent[next] = cur;
        open.push({g[next] + heuristic(nc, nr), next});
      }
    }
  }
  if (parent[id(b.x(), b.y())] < 0 && a != b) return {};
  std::vector<Vec2> path;
  for (std::int32_t cur = id(b.x(), b.y()); cur >= 0; cur = parent[cur])
    path.push_back(w.grid.centre(cur % W, cur / W));
  std::reverse(path.begin(), path.end());
  return path;
}

/// String pulling (keep only the corners needed for line of sight), then Chaikin corner cutting
/// where the cut stays clear: a smooth, short, collision-free path.
std::vector<Vec2> smoothPath(const World& w, const std::vector<Vec2>& raw, double clearance) {
  if (raw.size() < 3) return raw;
  std::vector<Vec2> pulled{raw.front()};
  std::size_t i = 0;
  while (i + 1 < raw.size()) {
    std::size_t j = raw.size() - 1;
    while (j > i + 1 && !segmentClear(w, raw[i], raw[j], clearance)) --j;
    pulled.push_back(raw[j]);
    i = j;
  }
  for (int iteration = 0; iteration < 3; ++iteration) {
    std::vector<Vec2> cut{pulled.front()};
    for (std::size_t k = 1; k + 1 < pulled.size(); ++k) {
      const Vec2 p = 0.75 * pulled[k] + 0.25 * pulled[k - 1];
      const Vec2 q = 0.75 * pulled[k] + 0.25 * pulled[k + 1];
      if (segmentClear(w, cut.back(), p, clearance) && segmentClear(w, p, q, clearance)) {
        cut.push_back(p);
        cut.push_back(q);
      } else {
        cut.push_back(pulled[k]);
      }
    }
    cut.push_back(pulled.back());
    pulled = cut;
  }
  return pulled;
}

Vec2 randomFreePoint(const World& w, std::mt19937_64& rng, double clearance) {
  std::uniform_int_distribution<int> col(0, w.grid.width - 1), row(0, w.grid.height - 1);
  for (int attempt = 0; attempt < 100000; ++attempt) {
    const int c = col(rng), r = row(rng);
    if (w.clearance[static_cast<std::size_t>(r) * w.grid.width + c] >= clearance) return w.grid.centre(c, r);
  }
  throw std::invalid_argument("the world has no free space with " + std::to_string(clearance) +
                              " m clearance");
}

/// Appends a smoothed planned path from the polyline's end to `to`; false when unreachable.
bool extendTo(const World& w, Polyline& line, const Vec2& to, double clearance) {
  const auto raw = planGrid(w, line.points.back(), to, clearance);
  if (raw.empty()) return false;
  auto smooth = smoothPath(w, raw, clearance);
  smooth.front() = line.points.back();
  for (const auto& p : smooth) line.append(p);
  return true;
}

/// A route through far-apart destinations, at least `length` metres long.
Polyline randomRoute(const World& w, std::mt19937_64& rng, const Vec2& start, double length, double clearance,
                     const std::vector<Vec2>& candidates) {
  Polyline line;
  line.append(start);
  const double extent = std::hypot(w.grid.width, w.grid.height) * w.grid.resolution;
  for (int attempt = 0; line.length() < length && attempt < 1000; ++attempt) {
    Vec2 to;
    if (!candidates.empty()) {
      std::uniform_int_distribution<std::size_t> pick(0, candidates.size() - 1);
      to = candidates[pick(rng)];
    } else {
      to = randomFreePoint(w, rng, clearance);
    }
    if ((to - line.points.back()).norm() < 0.3 * extent && attempt < 900) continue;  // far apart
    if (w.clearanceAt(to) < clearance) continue;
    extendTo(w, line, to, clearance);
  }
  if (line.length() < length) throw std::invalid_argument("could not plan a route long enough in this world");
  return line;
}

// ---- people -------------------------------------------------------------------------------
struct PersonState {
  bool present = false;
  Vec2 position = Vec2::Zero();
  Vec2 direction = Vec2(1, 0);
  double speed = 0.0;
};

/// A walker follows a route (back and forth) at a constant speed, present from `t_start`, standing
/// still until `t_walk`. An escort walks with the robot: offset along and across its route.
struct Person {
  bool escort = false;
  Polyline route;
  double speed = 1.0;
  double t_start = 0.0;  // appears (crossing walkers appear at their route's start)
  double t_walk = 0.0;   // stands still before this time
  // escort parameters
  double lead = 2.0, amplitude = 0.5, omega = 0.5, phase = 0.0, lateral = 0.5;
  // gait
  double walked = 0.0;
  Vec2 last_position = Vec2::Zero();
  bool seen = false;
  double gait_phase = 0.0;
};

struct Robot {
  Polyline route;
  double speed = 0.45;
  double turn_time = 0.0;  // initial turn in place from yaw 0 to the route's heading
  double initial_heading = 0.0;

  Pose2D pose(double t) const {
    constexpr double kTurnRate = 0.6;  // rad/s
    if (t < turn_time)
      return {route.points.front().x(), route.points.front().y(),
              initial_heading * std::min(1.0, t * kTurnRate / std::max(1e-9, std::abs(initial_heading)))};
    const double s = arcLength(t);
    const Vec2 p = route.at(s), d = route.direction(s);
    return {p.x(), p.y(), std::atan2(d.y(), d.x())};
  }
  double arcLength(double t) const { return std::max(0.0, (t - turn_time) * speed); }
};

/// First positive distance along the unit ray o + t d to a circle (c, r); infinity when missed.
double rayCircle(const Vec2& o, const Vec2& d, const Vec2& c, double r) {
  const Vec2 oc = o - c;
  const double b = d.dot(oc), cc = oc.squaredNorm() - r * r;
  const double disc = b * b - cc;
  if (disc < 0.0) return std::numeric_limits<double>::infinity();
  const double sq = std::sqrt(disc);
  const double t0 = -b - sq;
  if (t0 > 0.0) return t0;
  const double t1 = -b + sq;
  return t1 > 0.0 ? 0.0 : std::numeric_limits<double>::infinity();  // inside: immediate hit
}

/// Distance from p along unit direction d to the first blocked cell (Amanatides-Woo traversal).
double rayGrid(const World& w, const Vec2& p, const Vec2& d, double max_range) {
  const double res = w.grid.resolution;
  const Vec2 q = (p - w.grid.origin) / res;
  int c = static_cast<int>(std::floor(q.x())), r = static_cast<int>(std::floor(q.y()));
  if (w.isBlocked(c, r)) return 0.0;
  const int step_c = d.x() > 0 ? 1 : -1, step_r = d.y() > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  const double delta_c = d.x() != 0.0 ? std::abs(1.0 / d.x()) : inf;
  const double delta_r = d.y() != 0.0 ? std::abs(1.0 / d.y()) : inf;
  double t_c = d.x() != 0.0 ? ((d.x() > 0 ? (c + 1 - q.x()) : (q.x() - c)) * delta_c) : inf;
  double t_r = d.y() != 0.0 ? ((d.y() > 0 ? (r + 1 - q.y()) : (q.y() - r)) * delta_r) : inf;
  const double max_cells = max_range / res;
  for (;;) {
    double t;
    if (t_c < t_r) {
      t = t_c;
      t_c += delta_c;
      c += step_c;
    } else {
      t = t_r;
      t_r += delta_r;
      r += step_r;
    }
    if (t > max_cells) return inf;
    if (w.isBlocked(c, r)) return t * res;
  }
}

}  // namespace

// ---- public helpers ------------------------------------------------------------------------
std::string worldName(WorldKind kind) {
  switch (kind) {
    case WorldKind::Office:
      return "office";
    case WorldKind::Hall:
      return "hall";
    case WorldKind::Loop:
      return "loop";
    case WorldKind::Wean:
      return "wean";
  }
  return "office";
}

WorldKind parseWorld(const std::string& name) {
  for (WorldKind k : {WorldKind::Office, WorldKind::Hall, WorldKind::Loop, WorldKind::Wean})
    if (worldName(k) == name) return k;
  throw std::invalid_argument("unknown world '" + name + "' (office, hall, loop, wean)");
}

Pose2D perturbIncrement(const Pose2D& delta, const OdometryNoise& noise, std::mt19937_64& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double d = std::hypot(delta.x, delta.y);
  const double sigma_t = noise.translation * std::sqrt(d);
  const double sigma_r =
      noise.rotation_per_metre * std::sqrt(d) + noise.rotation_per_radian * std::sqrt(std::abs(delta.theta));
  const double ex = gauss(rng), ey = gauss(rng), er = gauss(rng);
  return {delta.x + sigma_t * ex, delta.y + 0.3 * sigma_t * ey,
          delta.theta + sigma_r * er + noise.heading_bias * d};
}

std::vector<std::string> odometryNoiseLevels() { return {"none", "good", "medium", "bad"}; }

OdometryNoise odometryNoiseLevel(const std::string& level) {
  const double deg = M_PI / 180.0;
  if (level == "none") return {};
  if (level == "good") return {0.005, 0.1 * deg, 0.3 * deg, 0.02 * deg};
  if (level == "medium") return {0.02, 0.5 * deg, 1.0 * deg, 0.1 * deg};
  if (level == "bad") return {0.05, 2.0 * deg, 3.0 * deg, 0.5 * deg};
  throw std::invalid_argument("unknown odometry noise level '" + level + "' (none, good, medium, bad)");
}

std::vector<std::string> sceneNames() {
  return {"sample", "sparse", "crowd", "dominant-crowd", "slow", "static", "stop-and-go", "loop", "wean"};
}

SceneParams namedScene(const std::string& name) {
  SceneParams c;
  c.name = name;
  if (name == "sample") {
    c.scans = 300;
    c.people = 4;
  } else if (name == "sparse") {
    c.scans = 1000;
    c.people = 6;
  } else if (name == "crowd") {
    c.world = WorldKind::Hall;
    c.scans = 1000;
    c.people = 25;
    c.person_speed_min = 0.6;
    c.person_speed_max = 1.5;
    c.crossing_fraction = 0.3;
  } else if (name == "dominant-crowd") {
    c.world = WorldKind::Hall;
    c.scans = 600;
    c.people = 20;
    c.escorts = 14;
    c.person_speed_min = 0.6;
    c.person_speed_max = 1.5;
    c.crossing_fraction = 0.6;
  } else if (name == "slow") {
    c.scans = 1000;
    c.people = 8;
    c.person_speed_min = 0.15;
    c.person_speed_max = 0.4;
  } else if (name == "static") {
    c.scans = 1000;
    c.people = 0;
  } else if (name == "stop-and-go") {
    c.scans = 1000;
    c.people = 8;
    c.stop_and_go_fraction = 0.5;
  } else if (name == "loop") {
    c.world = WorldKind::Loop;
    c.scans = 1400;
    c.people = 4;
    c.robot_speed = 0.5;
    c.odometry_noise = "bad";
  } else if (name == "wean") {
    c.world = WorldKind::Wean;
    c.scans = 1000;
    c.people = 8;
  } else {
    throw std::invalid_argument("unknown scene '" + name + "'");
  }
  return c;
}

// ---- the simulator ---------------------------------------------------------------------------
struct Simulator::Impl {
  SceneParams config;
  World world;
  OccupancyGrid map;  // map frame
  Vec2 start = Vec2::Zero();
  Robot robot;
  std::vector<Person> people;
  std::vector<std::vector<Vec2>> tracks;
  double duration = 0.0;

  PersonState stateOf(const Person& p, double t) const {
    PersonState s;
    if (t < p.t_start) return s;
    if (p.escort) {
      auto position = [&](double time) {
        const double base = robot.arcLength(time) + p.lead + p.amplitude * std::sin(p.omega * time + p.phase);
        const double along = std::clamp(base, 0.0, robot.route.length());
        const Vec2 d = robot.route.direction(along);
        return Vec2(robot.route.at(along) + p.lateral * Vec2(-d.y(), d.x()));
      };
      constexpr double dt = 0.05;
      const Vec2 a = position(t), b = position(t + dt);
      s.position = a;
      s.speed = (b - a).norm() / dt;
      s.direction =
          s.speed > 1e-6 ? Vec2((b - a) / (b - a).norm()) : robot.route.direction(robot.arcLength(t));
      s.present = world.clearanceAt(a) >= kLegSpread + kLegRadius;  // hidden inside furniture
      return s;
    }
    const double walking = std::max(0.0, t - std::max(p.t_start, p.t_walk));
    const double L = p.route.length();
    double d = std::fmod(walking * p.speed, 2.0 * L);  // back and forth along the route
    const bool back = d > L;
    if (back) d = 2.0 * L - d;
    s.present = true;
    s.position = p.route.at(d);
    s.direction = p.route.direction(d) * (back ? -1.0 : 1.0);
    s.speed = t < p.t_walk ? 0.0 : p.speed;
    return s;
  }

  void buildWorld(std::mt19937_64& rng) {
    switch (config.world) {
      case WorldKind::Office:
        world = officeWorld(rng);
        break;
      case WorldKind::Hall:
        world = hallWorld(rng);
        break;
      case WorldKind::Loop:
        world = loopWorld(rng);
        break;
      case WorldKind::Wean:
        world = weanWorld(config.wean_map);
        break;
    }
    computeClearance(world);
  }

  void planRobot(std::mt19937_64& rng) {
    const double needed = config.robot_speed * duration + 5.0;
    if (!world.fixed_route.empty()) {
      robot.route.append(world.fixed_route.front());
      for (std::size_t k = 1; robot.route.length() < needed; ++k)
        if (!extendTo(world, robot.route, world.fixed_route[k % world.fixed_route.size()], kRobotClearance))
          throw std::invalid_argument("the loop route is blocked");
    } else {
      std::vector<Vec2> candidates;
      for (const auto& p : world.destinations)
        if (world.clearanceAt(p) >= kRobotClearance) candidates.push_back(p);
      const Vec2 first =
          candidates.empty()
              ? randomFreePoint(world, rng, kRobotClearance + 0.3)
              : candidates[std::uniform_int_distribution<std::size_t>(0, candidates.size() - 1)(rng)];
      robot.route = randomRoute(world, rng, first, needed, kRobotClearance, candidates);
    }
    robot.speed = config.robot_speed;
    const Vec2 d = robot.route.direction(0.0, 0.5);
    robot.initial_heading = std::atan2(d.y(), d.x());
    robot.turn_time = std::abs(robot.initial_heading) / 0.6;
    start = robot.route.points.front();
  }

  /// Walkers go back and forth along their route, so it need not cover the whole scene.
  double walkerRouteLength(const Person& p) const {
    return std::min(p.speed * duration + 5.0, kMaxWalkerRoute);
  }

  /// A walker whose route crosses 1.2-3.5 m in front of the robot at a random time.
  bool planCrossing(Person& p, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int attempt = 0; attempt < 40; ++attempt) {
      const double tc = (0.05 + 0.9 * u(rng)) * duration;
      const Pose2D r = robot.pose(tc);
      const Vec2 dir(std::cos(r.theta), std::sin(r.theta)), normal(-dir.y(), dir.x());
      const Vec2 cross = Vec2(r.x, r.y) + (1.2 + 2.3 * u(rng)) * dir;
      if (world.clearanceAt(cross) < kPersonClearance) continue;
      const double side = u(rng) < 0.5 ? -1.0 : 1.0, reach = 3.0 + 3.0 * u(rng);
      Vec2 a = cross + side * reach * normal, b = cross - side * reach * normal;
      // pull the ends back towards the crossing point until they are free
      for (int k = 0; k < 60 && world.clearanceAt(a) < kPersonClearance; ++k) a += (cross - a) * 0.05;
      for (int k = 0; k < 60 && world.clearanceAt(b) < kPersonClearance; ++k) b += (cross - b) * 0.05;
      if ((a - cross).norm() < 1.0 || (b - cross).norm() < 1.0) continue;
      Polyline line;
      line.append(a);
      if (!extendTo(world, line, cross, kPersonClearance)) continue;
      const double to_cross = line.length();
      if (!extendTo(world, line, b, kPersonClearance)) continue;
      while (line.length() < walkerRouteLength(p))
        if (!extendTo(world, line, randomFreePoint(world, rng, kPersonClearance + 0.2), kPersonClearance))
          break;
      p.route = line;
      p.t_start = tc - to_cross / p.speed;
      p.t_walk = p.t_start;
      return true;
    }
    return false;
  }

  void planPeople(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < config.people; ++i) {
      Person p;
      p.speed = config.person_speed_min + u(rng) * (config.person_speed_max - config.person_speed_min);
      const bool crossing = u(rng) < config.crossing_fraction;
      if (!(crossing && planCrossing(p, rng))) {
        p.route = randomRoute(world, rng, randomFreePoint(world, rng, kPersonClearance + 0.2),
                              walkerRouteLength(p), kPersonClearance, {});
        p.t_start = -1.0;
        p.t_walk =
            u(rng) < config.stop_and_go_fraction ? 5.0 + u(rng) * std::max(1.0, 0.4 * duration - 5.0) : -1.0;
      }
      people.push_back(std::move(p));
    }
    for (int i = 0; i < config.escorts; ++i) {
      Person p;
      p.escort = true;
      p.t_start = -1.0;
      p.lead = -1.5 + 5.5 * u(rng);
      p.amplitude = 0.3 + 1.2 * u(rng);
      p.omega = 0.2 + 0.4 * u(rng);
      p.phase = 2.0 * M_PI * u(rng);
      p.lateral = (u(rng) < 0.5 ? -1.0 : 1.0) * (0.6 + 1.4 * u(rng));
      people.push_back(std::move(p));
    }
    tracks.resize(people.size());
  }

  void legsOf(Person& p, const PersonState& s, std::vector<Vec2>& legs) {
    if (p.seen) p.walked += (s.position - p.last_position).norm();
    p.seen = true;
    p.last_position = s.position;
    p.gait_phase = 2.0 * M_PI * p.walked / kStrideLength;
    const Vec2 side(-s.direction.y(), s.direction.x());
    const double swing = kStepAmplitude * std::sin(p.gait_phase);
    legs.push_back(s.position + kLegSpread * side + swing * s.direction);
    legs.push_back(s.position - kLegSpread * side - swing * s.direction);
  }
};

Simulator::Simulator(const SceneParams& config) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.config = config;
  if (config.scans == 0) throw std::invalid_argument("a scene needs at least one scan");
  if (config.scan_rate <= 0 || config.odometry_rate < config.scan_rate ||
      std::abs(std::fmod(config.odometry_rate, config.scan_rate)) > 1e-9)
    throw std::invalid_argument("the odometry rate must be a whole multiple of the scan rate");
  if (config.robot_speed <= 0.0 || config.robot_speed > 2.0)
    throw std::invalid_argument("robot speed must be in (0, 2] m/s");
  if (config.person_speed_min < 0.0 || config.person_speed_max < config.person_speed_min ||
      config.person_speed_max > 5.0)
    throw std::invalid_argument("person speeds must satisfy 0 <= min <= max <= 5 m/s");
  if (config.people < 0 || config.escorts < 0)
    throw std::invalid_argument("people counts must be non-negative");
  odometryNoiseLevel(config.odometry_noise);  // validates the level
  m.duration = static_cast<double>(config.scans) / config.scan_rate;
  std::mt19937_64 rng(config.seed);
  m.buildWorld(rng);
  m.planRobot(rng);
  m.planPeople(rng);
  m.map = m.world.grid;
  m.map.origin = m.world.grid.origin - m.start;
}

Simulator::~Simulator() = default;

const SceneParams& Simulator::config() const { return impl_->config; }
const OccupancyGrid& Simulator::map() const { return impl_->map; }
double Simulator::beamAngle(std::size_t i) const {
  return -M_PI / 2.0 + static_cast<double>(i) * M_PI / 180.0;
}
const std::vector<std::vector<Eigen::Vector2d>>& Simulator::personTracks() const { return impl_->tracks; }

void Simulator::run(const std::function<void(const OdometryRecord&)>& on_odometry,
                    const std::function<void(const SimScan&)>& on_scan) {
  Impl& m = *impl_;
  const SceneParams& c = m.config;
  const OdometryNoise noise = odometryNoiseLevel(c.odometry_noise);
  std::mt19937_64 rng(c.seed * 0x9E3779B97F4A7C15ull + 17);  // sensor and odometry noise
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int ratio = static_cast<int>(std::lround(c.odometry_rate / c.scan_rate));
  const std::size_t steps = (c.scans - 1) * static_cast<std::size_t>(ratio) + 1;
  Pose2D odometry, previous_truth;
  SimScan scan;
  std::vector<Vec2> legs;
  std::vector<int> leg_person;
  for (std::size_t j = 0; j < steps; ++j) {
    const double t = static_cast<double>(j) / c.odometry_rate;
    Pose2D truth = m.robot.pose(t);
    truth.x -= m.start.x();
    truth.y -= m.start.y();
    if (j > 0) {
      // Odometry: the true increment, corrupted (OdometryNoise's equations).
      odometry = compose(odometry, perturbIncrement(between(previous_truth, truth), noise, rng));
    }
    previous_truth = truth;
    on_odometry({t, odometry});
    if (j % static_cast<std::size_t>(ratio) != 0) continue;

    // ---- a scan --------------------------------------------------------------------------
    scan.index = j / static_cast<std::size_t>(ratio);
    scan.t = t;
    scan.truth = truth;
    scan.odometry = odometry;
    legs.clear();
    leg_person.clear();
    std::vector<double> person_speed(m.people.size(), 0.0);
    const Pose2D robot_world = m.robot.pose(t);
    for (std::size_t p = 0; p < m.people.size(); ++p) {
      const PersonState s = m.stateOf(m.people[p], t);
      if (!s.present) continue;
      person_speed[p] = s.speed;
      const std::size_t first = legs.size();
      m.legsOf(m.people[p], s, legs);
      for (std::size_t k = legs.size(); k-- > first;) {
        if ((legs[k] - Vec2(robot_world.x, robot_world.y)).norm() < kRobotFootprint + kLegRadius) {
          legs.erase(legs.begin() + static_cast<std::ptrdiff_t>(k));  // would be inside the robot
        }
      }
      leg_person.resize(legs.size(), static_cast<int>(p));
      m.tracks[p].push_back(s.position - m.start);
    }
    const Pose2D laser_world = compose(robot_world, {kLaserOffset, 0.0, 0.0});
    const Vec2 origin(laser_world.x, laser_world.y);
    const std::size_t n = beams();
    scan.ranges.assign(n, kNoReturnReading);
    scan.true_ranges.assign(n, std::numeric_limits<double>::infinity());
    scan.labels.assign(n, Label::Invalid);
    scan.hit_person.assign(n, -1);
    for (std::size_t i = 0; i < n; ++i) {
      const double a = laser_world.theta + beamAngle(i);
      const Vec2 d(std::cos(a), std::sin(a));
      double best = rayGrid(m.world, origin, d, c.max_range);
      int who = -1;
      for (std::size_t k = 0; k < legs.size(); ++k) {
        const double hit = rayCircle(origin, d, legs[k], kLegRadius);
        if (hit < best) {
          best = hit;
          who = leg_person[k];
        }
      }
      const double dropout = u(rng), measured = best + c.range_noise * gauss(rng);
      if (!(best < c.max_range) || dropout < c.dropout) continue;  // no return
      scan.true_ranges[i] = best;
      scan.ranges[i] = std::max(0.01, std::round(measured * 100.0) / 100.0);  // the log's 1 cm steps
      scan.hit_person[i] = who;
      scan.labels[i] = (who >= 0 && person_speed[static_cast<std::size_t>(who)] > kDynamicSpeed)
                           ? Label::Dynamic
                           : Label::Static;
    }
    scan.legs.clear();
    for (const auto& l : legs) scan.legs.push_back(l - m.start);
    scan.leg_person = leg_person;
    on_scan(scan);
  }
}

}  // namespace landscape::sim
