// Registration table: the project's ICP / point-to-plane / GICP / NDT and PCL's ICP, GICP and NDT
// on the two real pairs of ../shared/data/registration-pairs, error against the reference and ms
// per registration (median of 5 runs, everything included, one thread). Prints Markdown.
//   build/bin/results_registration [DATA_DIR]
#include <pcl/filters/voxel_grid.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/ndt.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "landscape/io/cloud_io.h"
#include "landscape/registration/registration.h"

using namespace landscape;

namespace {

struct Pair {
  std::string name;
  std::vector<Eigen::Vector3f> source, target;
  Eigen::Isometry3d reference;
  double voxel;
};

std::vector<Eigen::Vector3f> points(const Cloud& c, double min_range) {
  std::vector<Eigen::Vector3f> out;
  for (const auto& p : c)
    if (Eigen::Vector3f(p.x, p.y, p.z).norm() >= min_range) out.emplace_back(p.x, p.y, p.z);
  return out;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr pclDown(const std::vector<Eigen::Vector3f>& pts, double voxel) {
  auto c = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const auto& p : voxelDownsample(pts, voxel)) c->push_back({p.x(), p.y(), p.z()});
  return c;
}

struct Outcome {
  Eigen::Isometry3d T;
  double ms;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

Outcome timed(const std::function<Eigen::Isometry3d()>& f) {
  std::vector<double> ms;
  Eigen::Isometry3d T;
  for (int k = 0; k < 5; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    T = f();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  return {T, median(ms)};
}

template <typename Reg>
Eigen::Isometry3d runPcl(Reg& reg, const Pair& p) {
  reg.setInputSource(pclDown(p.source, p.voxel));
  reg.setInputTarget(pclDown(p.target, p.voxel));
  pcl::PointCloud<pcl::PointXYZ> out;
  reg.align(out);
  Eigen::Isometry3d T;
  T.matrix() = reg.getFinalTransformation().template cast<double>();
  return T;
}

}  // namespace

int main(int argc, char** argv) {
  std::string data = LANDSCAPE_SHARED_DATA;
  CLI::App app{"registration of the real pairs of registration-pairs by every method, against the reference"};
  app.add_option("data", data, "the shared data folder")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  std::vector<Pair> pairs;
  {
    Pair k;
    k.name = "koide";
    k.source = points(loadCloud(data + "/registration-pairs/koide/251371071.pcd"), 0.5);
    k.target = points(loadCloud(data + "/registration-pairs/koide/251370668.pcd"), 0.5);
    k.reference = readTransform(data + "/registration-pairs/koide/T_target_source.txt");
    k.voxel = 0.25;
    pairs.push_back(k);
    Pair c;
    c.name = "car";
    c.source = points(loadCloud(data + "/registration-pairs/libpointmatcher-car/car_cloud401.csv"), 0.0);
    c.target = points(loadCloud(data + "/registration-pairs/libpointmatcher-car/car_cloud400.csv"), 0.0);
    c.reference =
        readTransform(data + "/registration-pairs/libpointmatcher-car/carCloudList.csv", "car_cloud401");
    c.voxel = 0.1;
    pairs.push_back(c);
  }
  std::printf(
      "| method | pair | points (source / target) | error (cm) | error (deg) | ms "
      "|\n|---|---|---|---|---|---|\n");
  for (const auto& p : pairs) {
    auto row = [&](const char* name, const Outcome& o) {
      const Eigen::Isometry3d E = p.reference.inverse() * o.T;
      const double deg = Eigen::AngleAxisd(E.rotation()).angle() * 180.0 / M_PI;
      std::printf("| %s | %s | %zu / %zu | %.1f | %.2f | %.1f |\n", name, p.name.c_str(),
                  voxelDownsample(p.source, p.voxel).size(), voxelDownsample(p.target, p.voxel).size(),
                  100.0 * E.translation().norm(), deg, o.ms);
      std::fflush(stdout);
    };
    for (auto m : {RegistrationMethod::Icp, RegistrationMethod::Plane, RegistrationMethod::Gicp,
                   RegistrationMethod::Ndt}) {
      RegistrationParams s;
      s.method = m;
      s.voxel = p.voxel;
      const std::string name = "landscape " + registrationMethodName(m);
      row(name.c_str(), timed([&] { return registerClouds(p.source, p.target, s).T_target_source; }));
    }
    row("PCL ICP (max dist 1.0, 100 it, eps 1e-6)", timed([&] {
          pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
          icp.setMaxCorrespondenceDistance(1.0);
          icp.setMaximumIterations(100);
          icp.setTransformationEpsilon(1e-6);
          return runPcl(icp, p);
        }));
    row("PCL GICP (defaults)", timed([&] {
          pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
          return runPcl(gicp, p);
        }));
    row("PCL NDT (res 1.0, step 0.1, eps 1e-6)", timed([&] {
          pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ> ndt;
          ndt.setResolution(1.0);
          ndt.setStepSize(0.1);
          ndt.setTransformationEpsilon(1e-6);
          return runPcl(ndt, p);
        }));
  }
  return 0;
}
