// Rigid registration of two cloud files (see register_files.h).
#include "landscape/pipeline/register_files.h"

#include <pcl/common/transforms.h>

namespace landscape {
namespace {

std::vector<Eigen::Vector3f> pointsBeyond(const Cloud& cloud, double min_range) {
  std::vector<Eigen::Vector3f> out;
  out.reserve(cloud.size());
  for (const auto& p : cloud) {
    const Eigen::Vector3f v(p.x, p.y, p.z);
    if (v.norm() >= min_range) out.push_back(v);
  }
  return out;
}

}  // namespace

RegisterFilesResult registerFiles(const std::string& source_path, const std::string& target_path,
                                  const RegisterFilesParams& params) {
  const Cloud source = loadCloud(source_path, params.format);
  const Cloud target = loadCloud(target_path, params.format);
  const Eigen::Isometry3d init =
      params.init.empty() ? Eigen::Isometry3d::Identity() : readTransform(params.init);
  const std::vector<Eigen::Vector3f> source_points = pointsBeyond(source, params.min_range),
                                     target_points = pointsBeyond(target, params.min_range);
  RegisterFilesResult r;
  r.used =
      chooseRegistrationParams(params.registration, params.voxel, params.huber, source_points, target_points);
  r.registration = registerClouds(source_points, target_points, r.used, init);
  const Eigen::Matrix4d& T = r.registration.T_target_source.matrix();
  pcl::transformPointCloud(source, r.aligned, T.cast<float>());
  r.aligned.sensor_origin_.head<3>() =
      (r.registration.T_target_source * source.sensor_origin_.head<3>().cast<double>()).cast<float>();
  return r;
}

}  // namespace landscape
