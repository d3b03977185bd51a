// Registration: own ICP / point-to-plane / GICP on nanoflann, PCL's NDT.
#include "landscape/registration/registration.h"

#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/registration/ndt.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "core/line_source.h"
#include "core/name_table.h"
#include "landscape/core/error.h"
#include "landscape/core/point_index.h"

namespace landscape {

namespace {
const NameTable<RegistrationMethod> kRegistrationMethods = {{RegistrationMethod::Icp, "icp"},
                                                            {RegistrationMethod::Plane, "plane"},
                                                            {RegistrationMethod::Gicp, "gicp"},
                                                            {RegistrationMethod::Ndt, "ndt"}};
}  // namespace

std::string registrationMethodName(RegistrationMethod m) { return nameIn(kRegistrationMethods, m, "?"); }
std::vector<std::string> registrationMethodNames() { return namesIn(kRegistrationMethods); }
RegistrationMethod parseRegistrationMethod(const std::string& name) {
  return valueListed(kRegistrationMethods, name, "registration method");
}

namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr toPcl(const std::vector<Eigen::Vector3f>& points) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(points.size());
  for (const auto& p : points) cloud->push_back({p.x(), p.y(), p.z()});
  return cloud;
}

using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

/// exp of a twist (rotation vector, translation), applied on the left.
Eigen::Isometry3d expLeft(const Vector6& xi) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d w = xi.head<3>();
  const double angle = w.norm();
  if (angle > 1e-12) T.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  T.translation() = xi.tail<3>();
  return T;
}

/// Per-point local shape from its k nearest neighbours: covariance (GICP, regularised as in
/// Segal et al. 2009: eigenvalues 1, 1, 1e-3 in the principal frame) and normal (smallest axis).
struct LocalShape {
  std::vector<Eigen::Matrix3d> covariance;
  std::vector<Eigen::Vector3d> normal;
};

LocalShape localShapes(const IndexedScan& cloud, int k, bool planar) {
  LocalShape s;
  const auto& pts = cloud.odometryPoints();
  s.covariance.resize(pts.size());
  s.normal.resize(pts.size());
  std::vector<int> near;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    cloud.nearestK(pts[i], static_cast<std::size_t>(k), near);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int j : near) mean += pts[static_cast<std::size_t>(j)].cast<double>();
    mean /= static_cast<double>(std::max<std::size_t>(1, near.size()));
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (int j : near) {
      const Eigen::Vector3d d = pts[static_cast<std::size_t>(j)].cast<double>() - mean;
      C += d * d.transpose();
    }
    if (planar) {
      // 2D scans: the line's normal in the x-y plane (the z axis carries no variance at all)
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig2(C.topLeftCorner<2, 2>());
      const Eigen::Vector2d n = eig2.eigenvectors().col(0);
      s.normal[i] = Eigen::Vector3d(n.x(), n.y(), 0.0);
      const Eigen::Vector3d along(-n.y(), n.x(), 0.0);
      s.covariance[i] = s.normal[i] * s.normal[i].transpose() * 1e-3 + along * along.transpose() +
                        Eigen::Vector3d::UnitZ() * Eigen::Vector3d::UnitZ().transpose();
      continue;
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
    const Eigen::Matrix3d V = eig.eigenvectors();  // ascending eigenvalues
    s.normal[i] = V.col(0);
    s.covariance[i] = V * Eigen::Vector3d(1e-3, 1.0, 1.0).asDiagonal() * V.transpose();
  }
  return s;
}

/// The prior's term in a planar step's normal equations h x = -g, x = (rz, tx, ty) of the left
/// update T' = exp(x) T: the error e = (yaw - yaw0, t - t0) has de/dx = [1 0 0; -t_y 1 0; t_x 0 1]
/// (rows yaw, x, y), so h += J^T P' J and g += J^T P' e with P' the information in that order.
void addPrior(const PlanarPrior& prior, const Eigen::Isometry3d& T, Eigen::Matrix3d& h, Eigen::Vector3d& g) {
  const auto yaw = [](const Eigen::Isometry3d& X) { return std::atan2(X.linear()(1, 0), X.linear()(0, 0)); };
  const Eigen::Vector3d t = T.translation(), t0 = prior.pose.translation();
  const double dyaw = std::remainder(yaw(T) - yaw(prior.pose), 2 * M_PI);
  const Eigen::Vector3d e(dyaw, t.x() - t0.x(), t.y() - t0.y());
  Eigen::Matrix3d J;
  J << 1, 0, 0, -t.y(), 1, 0, t.x(), 0, 1;
  Eigen::Matrix3d P;  // (x, y, yaw) -> (yaw, x, y)
  const int o[3] = {2, 0, 1};
  for (int u = 0; u < 3; ++u)
    for (int v = 0; v < 3; ++v) P(u, v) = prior.information(o[u], o[v]);
  h += J.transpose() * P * J;
  g += J.transpose() * P * e;
}

/// One Gauss-Newton registration loop for the plane and GICP costs, and closed-form steps for ICP.
RegistrationResult iterate(const std::vector<Eigen::Vector3f>& source, const IndexedScan& target,
                           const RegistrationParams& st, const Eigen::Isometry3d& init,
                           const PlanarPrior* prior = nullptr) {
  RegistrationResult r;
  r.T_target_source = init;
  const auto& tp = target.odometryPoints();
  LocalShape target_shape, source_shape;
  if (st.method != RegistrationMethod::Icp) target_shape = localShapes(target, st.neighbours, st.planar);
  if (st.method == RegistrationMethod::Gicp) {
    const IndexedScan source_index(source, Eigen::Isometry3d::Identity());
    source_shape = localShapes(source_index, st.neighbours, st.planar);
  }
  const auto max_d = static_cast<float>(st.max_distance);
  Matrix6 H = Matrix6::Zero();
  for (int it = 0; it < st.max_iterations; ++it) {
    H.setZero();
    Vector6 b = Vector6::Zero();
    double error = 0.0, cost = 0.0;  // squared point distances, squared residuals of the method's cost
    std::size_t inliers = 0;
    std::vector<Eigen::Vector3f> src_in, dst_in;
    const Eigen::Matrix3d R = r.T_target_source.rotation();
    for (std::size_t i = 0; i < source.size(); ++i) {
      const Eigen::Vector3d q = r.T_target_source * source[i].cast<double>();
      const int j = target.nearest(q.cast<float>(), max_d);
      if (j < 0) continue;
      const Eigen::Vector3d t = tp[static_cast<std::size_t>(j)].cast<double>();
      const Eigen::Vector3d d = t - q;  // residual of the point-to-point form
      ++inliers;
      error += d.squaredNorm();
      if (st.method == RegistrationMethod::Icp) {
        cost += d.squaredNorm();
        src_in.push_back(q.cast<float>());
        dst_in.push_back(t.cast<float>());
        continue;
      }
      Eigen::Matrix<double, 3, 6> J;  // d(T' s) / d xi for T' = exp(xi) T: [-[q]x, I]
      J.leftCols<3>() = -skew(q);
      J.rightCols<3>() = Eigen::Matrix3d::Identity();
      if (st.method == RegistrationMethod::Plane) {
        // r = n^T (q - t): point-to-plane (point-to-line in 2D)
        const Eigen::Vector3d& n = target_shape.normal[static_cast<std::size_t>(j)];
        const double res = -n.dot(d);
        cost += res * res;
        const Eigen::Matrix<double, 1, 6> Jr = n.transpose() * J;
        const double w = (st.huber > 0 && std::abs(res) > st.huber) ? st.huber / std::abs(res) : 1.0;
        H += w * Jr.transpose() * Jr;
        b += w * Jr.transpose() * res;
      } else {
        // GICP: r = q - t with weight M = (C_t + R C_s R^T)^-1 (plane-to-plane)
        const Eigen::Matrix3d M = (target_shape.covariance[static_cast<std::size_t>(j)] +
                                   R * source_shape.covariance[i] * R.transpose())
                                      .inverse();
        const Eigen::Vector3d res = -d;
        const double m = std::sqrt(res.dot(M * res));
        cost += m * m;
        const double w = (st.huber > 0 && m > st.huber) ? st.huber / m : 1.0;
        H += w * J.transpose() * M * J;
        b += w * J.transpose() * M * res;
      }
    }
    r.iterations = it + 1;
    r.inlier_ratio = source.empty() ? 0.0 : static_cast<double>(inliers) / static_cast<double>(source.size());
    r.fitness = inliers ? error / static_cast<double>(inliers) : 0.0;
    r.residual_fitness = inliers ? cost / static_cast<double>(inliers) : 0.0;
    if (inliers < 6) break;
    Vector6 xi = Vector6::Zero();
    if (st.method == RegistrationMethod::Icp) {
      // closed form on the current correspondences (Umeyama), expressed as a left update
      Eigen::Matrix3Xd a(3, src_in.size()), c(3, dst_in.size());
      for (std::size_t k = 0; k < src_in.size(); ++k) {
        a.col(static_cast<Eigen::Index>(k)) = src_in[k].cast<double>();
        c.col(static_cast<Eigen::Index>(k)) = dst_in[k].cast<double>();
      }
      Eigen::Isometry3d D(Eigen::umeyama(a, c, false));
      if (st.planar) {
        const double yaw = std::atan2(D.linear()(1, 0), D.linear()(0, 0));
        D.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        D.translation().z() = 0.0;
      }
      r.T_target_source = D * r.T_target_source;
      const Eigen::AngleAxisd aa(D.rotation());
      xi.head<3>() = aa.angle() * aa.axis();
      xi.tail<3>() = D.translation();
    } else {
      if (st.planar) {  // x, y, yaw only: rows / columns rz, tx, ty
        const int idx[3] = {2, 3, 4};
        Eigen::Matrix3d h;
        Eigen::Vector3d g;
        for (int u = 0; u < 3; ++u) {
          g(u) = b(idx[u]);
          for (int v = 0; v < 3; ++v) h(u, v) = H(idx[u], idx[v]);
        }
        if (prior) addPrior(*prior, r.T_target_source, h, g);
        const Eigen::Vector3d x = h.ldlt().solve(-g);
        for (int u = 0; u < 3; ++u) xi(idx[u]) = x(u);
      } else {
        xi = H.ldlt().solve(-b);
      }
      r.T_target_source = expLeft(xi) * r.T_target_source;
    }
    if (xi.tail<3>().norm() < st.translation_epsilon && xi.head<3>().norm() < st.rotation_epsilon) {
      r.converged = true;
      break;
    }
  }
  r.information = H;
  return r;
}

RegistrationResult ndt(const std::vector<Eigen::Vector3f>& source, const std::vector<Eigen::Vector3f>& target,
                       const RegistrationParams& st, const Eigen::Isometry3d& init) {
  pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ> reg;
  reg.setResolution(static_cast<float>(st.ndt_resolution));
  reg.setStepSize(0.1);
  reg.setTransformationEpsilon(1e-6);  // not the tutorial's 0.01: PCL 1.13 compares the squared step
  reg.setMaximumIterations(st.max_iterations);
  reg.setInputSource(toPcl(source));
  reg.setInputTarget(toPcl(target));
  pcl::PointCloud<pcl::PointXYZ> aligned;
  reg.align(aligned, init.matrix().cast<float>());
  RegistrationResult r;
  r.T_target_source.matrix() = reg.getFinalTransformation().cast<double>();
  r.converged = reg.hasConverged();
  r.iterations = reg.getFinalNumIteration();
  r.fitness = reg.getFitnessScore(st.max_distance * st.max_distance);
  return r;
}

}  // namespace

Eigen::Isometry3d readTransform(const std::string& path, const std::string& row) {
  LineSource source(path);
  std::vector<double> values;
  std::vector<std::string_view> fields;
  std::string_view line;
  std::size_t at = 0;
  while (source.next(line)) {
    if (!row.empty() && line.substr(0, row.size()) != row) continue;
    std::string text(line);
    for (auto& c : text)
      if (c == ',') c = ' ';
    splitFields(text, fields);
    std::size_t first = 0;
    if (!row.empty()) {
      if (fields.size() < 16)
        throw InputError(path, source.lineNumber(), "row '" + row + "' has fewer than 16 numbers");
      first = fields.size() - 16;
      values.clear();
    }
    for (std::size_t i = first; i < fields.size(); ++i)
      values.push_back(parseNumber(fields[i], source, "matrix entry"));
    at = source.lineNumber();
    if (!row.empty()) break;
  }
  if (values.size() != 16)
    throw InputError(path, at, "expected 16 numbers (a 4x4 matrix), found " + std::to_string(values.size()));
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = values[static_cast<std::size_t>(i)];
  if (!m.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-6))
    throw InputError(path, at, "last row must be 0 0 0 1");
  if (std::abs(m.topLeftCorner<3, 3>().determinant() - 1.0) > 1e-3)
    throw InputError(path, at, "the rotation block is not a rotation (determinant != 1)");
  Eigen::Isometry3d T;
  T.matrix() = m;
  return T;
}

std::vector<Eigen::Vector3f> voxelDownsample(const std::vector<Eigen::Vector3f>& points, double voxel) {
  if (voxel <= 0.0) return points;
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(toPcl(points));
  const auto v = static_cast<float>(voxel);
  grid.setLeafSize(v, v, v);
  pcl::PointCloud<pcl::PointXYZ> out;
  grid.filter(out);
  std::vector<Eigen::Vector3f> result;
  result.reserve(out.size());
  for (const auto& p : out) result.emplace_back(p.x, p.y, p.z);
  return result;
}

namespace {

bool isReturn(const Eigen::Vector3f& p) { return p.allFinite() && p.norm() >= kNoReturnRadius; }

/// The returns of `points`, counting what was left out in `no_returns`.
std::vector<Eigen::Vector3f> returnsOnly(const std::vector<Eigen::Vector3f>& points,
                                         std::size_t& no_returns) {
  std::vector<Eigen::Vector3f> out;
  out.reserve(points.size());
  for (const auto& p : points)
    if (isReturn(p)) out.push_back(p);
  no_returns += points.size() - out.size();
  return out;
}

}  // namespace

double autoVoxel(const std::vector<Eigen::Vector3f>& source, const std::vector<Eigen::Vector3f>& target) {
  std::vector<float> range;
  range.reserve(source.size() + target.size());
  for (const auto* cloud : {&source, &target})
    for (const auto& p : *cloud)
      if (isReturn(p)) range.push_back(p.norm());
  if (range.empty()) return kMinAutoVoxel;
  const auto middle = range.begin() + static_cast<std::ptrdiff_t>(range.size() / 2);
  std::nth_element(range.begin(), middle, range.end());
  const double voxel = std::round(100.0 * kVoxelPerMedianRange * *middle) / 100.0;
  return std::clamp(voxel, kMinAutoVoxel, kMaxAutoVoxel);
}

RegistrationParams autoRegistrationParams(const std::vector<Eigen::Vector3f>& source,
                                          const std::vector<Eigen::Vector3f>& target,
                                          RegistrationParams base) {
  base.voxel = autoVoxel(source, target);
  base.huber = base.voxel;
  base.neighbours = kAutoNeighbours;
  return base;
}

RegistrationParams cloudRegistrationDefaults() {
  RegistrationParams s;
  s.neighbours = kAutoNeighbours;
  return s;
}

RegistrationParams chooseRegistrationParams(RegistrationParams base, std::optional<double> voxel,
                                            std::optional<double> huber,
                                            const std::vector<Eigen::Vector3f>& source,
                                            const std::vector<Eigen::Vector3f>& target) {
  base.voxel = voxel ? *voxel : autoVoxel(source, target);
  base.huber = huber ? *huber : base.voxel;
  return base;
}

RegistrationResult registerClouds(const std::vector<Eigen::Vector3f>& source,
                                  const std::vector<Eigen::Vector3f>& target,
                                  const RegistrationParams& settings, const Eigen::Isometry3d& init) {
  return registerClouds(source, target, settings, init, PlanarPrior{});
}

RegistrationResult registerClouds(const std::vector<Eigen::Vector3f>& source,
                                  const std::vector<Eigen::Vector3f>& target,
                                  const RegistrationParams& settings, const Eigen::Isometry3d& init,
                                  const PlanarPrior& prior) {
  const auto started = std::chrono::steady_clock::now();
  std::size_t no_returns = 0;
  const auto src = voxelDownsample(returnsOnly(source, no_returns), settings.voxel);
  const auto dst = voxelDownsample(returnsOnly(target, no_returns), settings.voxel);
  RegistrationResult r;
  if (settings.method == RegistrationMethod::Ndt) {
    r = ndt(src, dst, settings, init);
  } else {
    const IndexedScan target_index(dst, Eigen::Isometry3d::Identity());
    const bool with_prior = settings.planar && !prior.information.isZero();
    r = iterate(src, target_index, settings, init, with_prior ? &prior : nullptr);
  }
  r.source_points = src.size();
  r.target_points = dst.size();
  r.no_returns = no_returns;
  r.milliseconds =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  return r;
}

}  // namespace landscape
