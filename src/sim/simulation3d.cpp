// A spinning 3D LiDAR among moving people and cars (see simulation3d.h).
#include "landscape/sim/simulation3d.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <stdexcept>

#include "core/atomic_output.h"
#include "landscape/core/error.h"
#include "landscape/core/trajectory.h"
#include "landscape/map/occupancy_map.h"

namespace landscape::sim3d {
namespace {

constexpr double kNoHit = std::numeric_limits<double>::infinity();

/// An axis-aligned box.
struct Box {
  Eigen::Vector3d lo, hi;
  Semantic semantic;
};

/// A vertical cylinder standing on z0 up to z1.
struct Cylinder {
  Eigen::Vector2d centre;
  double radius, z0, z1;
  Semantic semantic;
};

/// Ray o + t d (t > 0) against a box: the entry distance (slab method), kNoHit when it misses.
double hitBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Box& b) {
  double t0 = 0.0, t1 = kNoHit;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < b.lo[a] || o[a] > b.hi[a]) return kNoHit;
      continue;
    }
    double near = (b.lo[a] - o[a]) / d[a], far = (b.hi[a] - o[a]) / d[a];
    if (near > far) std::swap(near, far);
    t0 = std::max(t0, near);
    t1 = std::min(t1, far);
    if (t0 > t1) return kNoHit;
  }
  return t0 > 0.0 ? t0 : kNoHit;
}

/// Ray against a vertical cylinder: its side |o_xy + t d_xy - c| = r with z in [z0, z1], or its
/// top disc z = z1 (people seen from a roof-mounted scanner).
double hitCylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Cylinder& c) {
  double best = kNoHit;
  const Eigen::Vector2d p = o.head<2>() - c.centre, v = d.head<2>();
  const double a = v.squaredNorm(), b = 2.0 * p.dot(v), cc = p.squaredNorm() - c.radius * c.radius;
  const double disc = b * b - 4.0 * a * cc;
  if (a > 1e-12 && disc >= 0.0) {
    const double t = (-b - std::sqrt(disc)) / (2.0 * a);
    const double z = o.z() + t * d.z();
    if (t > 0.0 && z >= c.z0 && z <= c.z1) best = t;
  }
  if (std::abs(d.z()) > 1e-12) {
    const double t = (c.z1 - o.z()) / d.z();
    if (t > 0.0 && t < best && (p + t * v).squaredNorm() <= c.radius * c.radius) best = t;
  }
  return best;
}

/// A mover goes from `a` to `b` and back at `speed`; with a pause it stands still for `pause`
/// seconds from `pause_at` on (stop and go).
struct Mover {
  Eigen::Vector2d a, b;
  double speed;
  double pause_at = -1.0, pause = 0.0;
  bool car = false;
  Eigen::Vector2d at(double t) const {
    if (pause_at >= 0.0 && t > pause_at) t = t < pause_at + pause ? pause_at : t - pause;
    const double length = (b - a).norm();
    if (length < 1e-9) return a;
    double s = std::fmod(t * speed, 2.0 * length);
    if (s > length) s = 2.0 * length - s;
    return a + (b - a) * (s / length);
  }
};

}  // namespace

struct LidarSimulator::World {
  std::vector<Box> boxes;           // static
  std::vector<Cylinder> cylinders;  // static
  std::vector<Mover> movers;
  Eigen::Vector2d start, direction;  // the platform's straight path (street)
  double loop_radius = 0.0;          // > 0: the platform drives a circle (hall)
  std::mt19937_64 rng;
};

const std::vector<std::string>& sceneNames() {
  static const std::vector<std::string> names = {"street", "hall"};
  return names;
}

SceneParams namedScene(const std::string& name) {
  SceneParams s;
  s.scene = name;
  if (name == "street") return s;
  if (name == "hall") {
    s.vehicle_speed = 1.2;
    s.people = 16;
    s.cars = 2;  // forklifts
    return s;
  }
  throw std::invalid_argument("unknown 3D scene '" + name + "' (street, hall)");
}

LidarSimulator::LidarSimulator(const SceneParams& settings)
    : settings_(settings), world_(std::make_unique<World>()) {
  World& w = *world_;
  w.rng.seed(settings.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double duration = settings.frames / settings.rate;
  auto addPause = [&](Mover& m) {
    if (u(w.rng) < settings.stop_and_go) {
      m.pause_at = u(w.rng) * duration * 0.6;
      m.pause = 2.0 + u(w.rng) * 4.0;
    }
  };
  if (settings.scene == "street") {
    const double length = settings.vehicle_speed * duration + 60.0;
    w.start = {0.0, -1.5};
    w.direction = {1.0, 0.0};
    // facades with gaps between buildings, poles along both kerbs, parked cars
    for (double x = -30.0; x < length; x += 18.0) {
      const double gap = 2.0 + 4.0 * u(w.rng);
      w.boxes.push_back({{x, 8.0, 0.0}, {x + 18.0 - gap, 20.0, 8.0 + 10.0 * u(w.rng)}, Semantic::Building});
      w.boxes.push_back(
          {{x + 3.0, -20.0, 0.0}, {x + 21.0 - gap, -8.0, 8.0 + 10.0 * u(w.rng)}, Semantic::Building});
    }
    for (double x = -20.0; x < length; x += 15.0) {
      w.cylinders.push_back({{x, 6.5}, 0.12, 0.0, 5.0, Semantic::Pole});
      w.cylinders.push_back({{x + 7.0, -6.5}, 0.12, 0.0, 5.0, Semantic::Pole});
    }
    for (double x = -10.0; x < length; x += 9.0 + 6.0 * u(w.rng)) {
      const double y = u(w.rng) < 0.5 ? 4.2 : -5.8;
      w.boxes.push_back({{x, y, 0.0}, {x + 4.5, y + 1.8, 1.5}, Semantic::Car});
    }
    for (int i = 0; i < settings.people; ++i) {
      Mover m;
      const double x = u(w.rng) * (length - 20.0);
      const double side = u(w.rng) < 0.5 ? 6.0 : -6.5;
      if (u(w.rng) < 0.3) {  // crossing the street
        m.a = {x, -7.0};
        m.b = {x + 2.0 * u(w.rng), 7.0};
      } else {
        m.a = {x, side};
        m.b = {x + (u(w.rng) < 0.5 ? 30.0 : -30.0), side + 0.5 * u(w.rng)};
      }
      m.speed = 0.8 + 0.8 * u(w.rng);
      addPause(m);
      w.movers.push_back(m);
    }
    for (int i = 0; i < settings.cars; ++i) {
      Mover m;
      m.car = true;
      // the opposite lane, both ways (the platform drives in its own lane at y = -1.5)
      const bool oncoming = i % 2 == 1;
      const double x = u(w.rng) * length;
      m.a = {x, 1.5};
      m.b = {oncoming ? x - 400.0 : x + 400.0, m.a.y()};
      m.speed = 4.0 + 6.0 * u(w.rng);
      addPause(m);
      w.movers.push_back(m);
    }
  } else {
    // a 40 m x 24 m hall, 6 m high, with a grid of pillars; the platform drives a circle
    w.loop_radius = 7.0;
    w.boxes.push_back({{-20.3, -12.0, 0.0}, {-20.0, 12.0, 6.0}, Semantic::Building});
    w.boxes.push_back({{20.0, -12.0, 0.0}, {20.3, 12.0, 6.0}, Semantic::Building});
    w.boxes.push_back({{-20.0, -12.3, 0.0}, {20.0, -12.0, 6.0}, Semantic::Building});
    w.boxes.push_back({{-20.0, 12.0, 0.0}, {20.0, 12.3, 6.0}, Semantic::Building});
    w.boxes.push_back({{-20.0, -12.0, 6.0}, {20.0, 12.0, 6.3}, Semantic::Building});  // the roof
    for (double x = -15.0; x <= 15.0; x += 10.0)
      for (double y = -10.0; y <= 10.0; y += 20.0)
        w.cylinders.push_back({{x, y}, 0.35, 0.0, 6.0, Semantic::Pole});
    for (int i = 0; i < 4; ++i)
      w.boxes.push_back(
          {{-18.0 + 9.0 * i, 10.0, 0.0}, {-16.0 + 9.0 * i, 11.5, 1.2}, Semantic::Car});  // crates
    for (int i = 0; i < settings.people + settings.cars; ++i) {
      Mover m;
      m.car = i >= settings.people;
      m.a = {-18.0 + 36.0 * u(w.rng), -10.0 + 20.0 * u(w.rng)};
      m.b = {-18.0 + 36.0 * u(w.rng), -10.0 + 20.0 * u(w.rng)};
      m.speed = m.car ? 1.5 + 1.5 * u(w.rng) : 0.6 + 0.9 * u(w.rng);
      addPause(m);
      w.movers.push_back(m);
    }
  }
}

LidarSimulator::~LidarSimulator() = default;

bool LidarSimulator::next(SimFrame& frame) {
  if (frame_ >= settings_.frames) return false;
  const World& w = *world_;
  const LidarParams& lidar = settings_.lidar;
  const double t = frame_ / settings_.rate;
  // the platform's pose: straight down the street, or round the hall's circle
  Eigen::Vector2d position;
  double yaw;
  if (w.loop_radius > 0.0) {
    const double angle = settings_.vehicle_speed * t / w.loop_radius;
    position = {w.loop_radius * std::cos(angle), w.loop_radius * std::sin(angle)};
    yaw = angle + M_PI / 2.0;
  } else {
    position = w.start + w.direction * (settings_.vehicle_speed * t);
    yaw = std::atan2(w.direction.y(), w.direction.x());
  }
  frame.pose = Eigen::Translation3d(position.x(), position.y(), lidar.mount_height) *
               Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
  // the movers now: people as cylinders, cars as boxes (aligned with the axes they drive along)
  std::vector<Box> moving_boxes;
  std::vector<Cylinder> moving_cylinders;
  for (const Mover& m : w.movers) {
    const Eigen::Vector2d c = m.at(t);
    if (m.car) {
      const bool along_x = std::abs(m.b.x() - m.a.x()) >= std::abs(m.b.y() - m.a.y());
      const Eigen::Vector2d half = along_x ? Eigen::Vector2d(2.25, 0.9) : Eigen::Vector2d(0.9, 2.25);
      moving_boxes.push_back({{c.x() - half.x(), c.y() - half.y(), 0.0},
                              {c.x() + half.x(), c.y() + half.y(), 1.5},
                              Semantic::MovingCar});
    } else {
      moving_cylinders.push_back({c, 0.25, 0.0, 1.75, Semantic::MovingPerson});
    }
  }
  std::normal_distribution<double> noise(0.0, lidar.range_noise);
  auto& rng = world_->rng;
  frame.cloud.clear();
  frame.semantic.clear();
  frame.dynamic.clear();
  const Eigen::Vector3d origin = frame.pose.translation();
  const Eigen::Matrix3d R = frame.pose.linear();
  for (int ring = 0; ring < lidar.rings; ++ring) {
    const double elevation =
        lidar.rings == 1
            ? lidar.elevation_min
            : lidar.elevation_min + (lidar.elevation_max - lidar.elevation_min) * ring / (lidar.rings - 1);
    for (int column = 0; column < lidar.columns; ++column) {
      const double azimuth = 2.0 * M_PI * column / lidar.columns;
      const Eigen::Vector3d local(std::cos(elevation) * std::cos(azimuth),
                                  std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
      const Eigen::Vector3d d = R * local;
      double best = d.z() < 0.0 ? -origin.z() / d.z() : kNoHit;  // the ground
      Semantic semantic = Semantic::Road;
      bool dynamic = false;
      auto consider = [&](double range, Semantic s, bool moving) {
        if (range < best) {
          best = range;
          semantic = s;
          dynamic = moving;
        }
      };
      for (const Box& b : w.boxes) consider(hitBox(origin, d, b), b.semantic, false);
      for (const Cylinder& c : w.cylinders) consider(hitCylinder(origin, d, c), c.semantic, false);
      for (const Box& b : moving_boxes) consider(hitBox(origin, d, b), b.semantic, true);
      for (const Cylinder& c : moving_cylinders) consider(hitCylinder(origin, d, c), c.semantic, true);
      if (!(best >= lidar.min_range && best <= lidar.max_range)) continue;
      const Eigen::Vector3d p = local * (best + noise(rng));
      BeamPoint point;
      point.x = static_cast<float>(p.x());
      point.y = static_cast<float>(p.y());
      point.z = static_cast<float>(p.z());
      point.intensity = 0.0f;
      point.beam = static_cast<std::uint32_t>(ring * lidar.columns + column);
      frame.cloud.push_back(point);
      frame.semantic.push_back(semantic);
      frame.dynamic.push_back(dynamic ? 1 : 0);
    }
  }
  frame.cloud.width = static_cast<std::uint32_t>(frame.cloud.size());
  frame.cloud.height = 1;
  frame.cloud.is_dense = true;
  // odometry: the true step, overstated by drift_scale and turned by drift_yaw per metre
  if (frame_ == 0) {
    odometry_ = frame.pose;
  } else {
    Eigen::Isometry3d step = previous_pose_.inverse() * frame.pose;
    const double length = step.translation().norm();
    step.translation() *= 1.0 + settings_.drift_scale;
    step.linear() =
        Eigen::AngleAxisd(settings_.drift_yaw * length, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
        step.linear();
    odometry_ = odometry_ * step;
  }
  previous_pose_ = frame.pose;
  frame.odometry = odometry_;
  const Eigen::Vector3d seen_at = odometry_.translation();
  frame.cloud.sensor_origin_ =
      Eigen::Vector4f(static_cast<float>(seen_at.x()), static_cast<float>(seen_at.y()),
                      static_cast<float>(seen_at.z()), 0.0f);
  frame.cloud.sensor_orientation_ = Eigen::Quaternionf(odometry_.linear().cast<float>());
  ++frame_;
  return true;
}

namespace {

void writeBinary(const std::string& path, const void* data, std::size_t bytes) {
  AtomicFile file(path);
  std::ofstream out(file.temporaryPath(), std::ios::binary);
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
  out.flush();
  if (!out) throw OutputError(path, "write failed (disk full?)");
  out.close();
  file.commit();
}

std::string numbered(const std::string& folder, const char* sub, int index, const char* extension) {
  char name[32];
  std::snprintf(name, sizeof name, "%06d", index);
  return (std::filesystem::path(folder) / sub / (std::string(name) + extension)).string();
}

}  // namespace

SequenceCounts writeSequence(const SceneParams& settings, const std::string& folder, bool kitti,
                             double gt_voxel) {
  namespace fs = std::filesystem;
  for (const char* sub : {"pcd", "velodyne", "labels"}) {
    if (!kitti && std::string(sub) != "pcd") continue;
    std::error_code ec;
    fs::create_directories(fs::path(folder) / sub, ec);
    if (ec) throw OutputError(folder, "cannot create " + std::string(sub) + "/: " + ec.message());
  }
  LidarSimulator simulator(settings);
  SimFrame frame;
  SequenceCounts counts;
  VoxelPoints gt(gt_voxel);
  std::vector<std::uint8_t> gt_dynamic;
  std::string poses;
  Trajectory3 truth;  // trajectory.tum: stamped with the frame index, as FrameReader stamps the frames
  while (simulator.next(frame)) {
    const int index = static_cast<int>(counts.frames++);
    truth.push_back({static_cast<double>(index), frame.pose});
    savePcdAtomic(numbered(folder, "pcd", index, ".pcd"), inWorldFrame(frame.cloud));
    const Eigen::Isometry3f T = frame.pose.cast<float>();
    for (std::size_t i = 0; i < frame.cloud.size(); ++i) {
      const auto& p = frame.cloud[i];
      if (gt.add(T * Eigen::Vector3f(p.x, p.y, p.z))) gt_dynamic.push_back(frame.dynamic[i]);
      counts.dynamic_points += frame.dynamic[i];
    }
    counts.points += frame.cloud.size();
    char line[512];
    const Eigen::Matrix<double, 3, 4> P = frame.pose.matrix().topRows<3>();
    std::snprintf(line, sizeof line, "%.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", P(0, 0),
                  P(0, 1), P(0, 2), P(0, 3), P(1, 0), P(1, 1), P(1, 2), P(1, 3), P(2, 0), P(2, 1), P(2, 2),
                  P(2, 3));
    poses += line;
    if (kitti) {
      std::vector<float> bin;
      std::vector<std::uint32_t> labels;
      bin.reserve(frame.cloud.size() * 4);
      for (std::size_t i = 0; i < frame.cloud.size(); ++i) {
        const auto& p = frame.cloud[i];
        bin.insert(bin.end(), {p.x, p.y, p.z, p.intensity});
        labels.push_back(static_cast<std::uint32_t>(frame.semantic[i]));
      }
      writeBinary(numbered(folder, "velodyne", index, ".bin"), bin.data(), bin.size() * sizeof(float));
      writeBinary(numbered(folder, "labels", index, ".label"), labels.data(),
                  labels.size() * sizeof(std::uint32_t));
    }
  }
  Cloud cloud;
  cloud.reserve(gt.size());
  for (std::size_t i = 0; i < gt.size(); ++i) {
    BeamPoint b;
    b.x = gt.points()[i].x(), b.y = gt.points()[i].y(), b.z = gt.points()[i].z();
    b.intensity = gt_dynamic[i] ? 1.0f : 0.0f;
    b.beam = static_cast<std::uint32_t>(i);
    cloud.push_back(b);
    counts.gt_dynamic_points += gt_dynamic[i];
  }
  counts.gt_points = cloud.size();
  savePcdAtomic((fs::path(folder) / "gt_cloud.pcd").string(), cloud);
  writeTextAtomic((fs::path(folder) / "poses.txt").string(), poses);
  if (!truth.empty()) {
    const Eigen::Isometry3d first_inverse = truth.front().pose.inverse();
    for (auto& s : truth) s.pose = first_inverse * s.pose;
  }
  writeTum((fs::path(folder) / "trajectory.tum").string(), truth);
  return counts;
}

}  // namespace landscape::sim3d
