// `landscape register SOURCE TARGET`: the rigid transform T_target_source between two clouds.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "core/atomic_output.h"
#include "landscape/core/error.h"
#include "landscape/io/cloud_io.h"
#include "landscape/pipeline/register_files.h"

namespace landscape::cli {
namespace {

struct RegisterOptions {
  std::string source, target, json, out;
  std::string voxel = kAuto, huber = kAuto;
  std::string method = registrationMethodName(RegistrationParams{}.method);
  RegisterFilesParams params;
};

void runRegister(RegisterOptions& opt) {
  for (const std::string* path : {&opt.out, &opt.json})
    if (!path->empty()) checkOutputPath(*path);  // before the work
  RegisterFilesParams p = opt.params;
  p.registration.method = parseRegistrationMethod(opt.method);
  if (opt.voxel != kAuto) p.voxel = std::stod(opt.voxel);
  if (opt.huber != kAuto) p.huber = std::stod(opt.huber);
  const RegisterFilesResult result = registerFiles(opt.source, opt.target, p);
  const RegistrationResult& r = result.registration;
  const RegistrationParams& settings = result.used;
  const Eigen::Matrix4d& T = r.T_target_source.matrix();
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < 4; ++i) rows.push_back({T(i, 0), T(i, 1), T(i, 2), T(i, 3)});
  const nlohmann::json j = {{"source", opt.source},
                            {"target", opt.target},
                            {"method", opt.method},
                            {"T_target_source", rows},
                            {"converged", r.converged},
                            {"iterations", r.iterations},
                            {"fitness", r.fitness},
                            {"residual_fitness", r.residual_fitness},
                            {"inlier_ratio", r.inlier_ratio},
                            {"source_points", r.source_points},
                            {"target_points", r.target_points},
                            {"no_returns", r.no_returns},
                            {"voxel", settings.voxel},
                            {"huber", settings.huber},
                            {"time_ms", r.milliseconds}};
  if (!opt.out.empty()) savePcdAtomic(opt.out, result.aligned);
  if (!opt.json.empty()) writeTextAtomic(opt.json, j.dump(2) + "\n");
  std::printf("T_target_source (%s, %s, %d iterations, %.1f ms):\n", opt.method.c_str(),
              r.converged ? "converged" : "not converged", r.iterations, r.milliseconds);
  for (int i = 0; i < 4; ++i)
    std::printf("  %12.6f %12.6f %12.6f %12.6f\n", T(i, 0), T(i, 1), T(i, 2), T(i, 3));
  std::printf(
      "fitness %.6f m^2 (residual %.6f), inlier ratio %.3f, %zu source / %zu target points (voxel %.2f m, "
      "huber %.2f m; %zu no-returns left out)\n",
      r.fitness, r.residual_fitness, r.inlier_ratio, r.source_points, r.target_points, settings.voxel,
      settings.huber, r.no_returns);
}

}  // namespace

void addRegisterCommand(CLI::App& app) {
  auto opt = std::make_shared<RegisterOptions>();
  RegistrationParams& s = opt->params.registration;
  CLI::App* cmd = app.add_subcommand("register", "rigid registration of two clouds: T_target_source");
  cmd->add_option("source", opt->source, "cloud to move (PCD, PLY, CSV, KITTI)")->required();
  cmd->add_option("target", opt->target, "cloud to align onto")->required();
  addFormatOption(*cmd, opt->params.format);
  cmd->add_option("--method", opt->method, "icp, plane (point-to-plane), gicp or ndt")
      ->check(CLI::IsMember(registrationMethodNames()))
      ->capture_default_str();
  char voxel_rule[96];
  std::snprintf(voxel_rule, sizeof voxel_rule, "auto: 1/%g of the median range, %g-%g m",
                1.0 / kVoxelPerMedianRange, kMinAutoVoxel, kMaxAutoVoxel);
  cmd->add_option("--voxel", opt->voxel, "voxel downsampling, m (0: none; " + std::string(voxel_rule) + ")")
      ->check(autoOrNumber(0.0, "m"))
      ->capture_default_str();
  cmd->add_option("--max-distance", s.max_distance, "correspondence rejection distance, m")
      ->capture_default_str();
  cmd->add_option("--max-iterations", s.max_iterations, "iteration limit")->capture_default_str();
  cmd->add_option("--huber", opt->huber, "Huber kernel width, m (0: least squares; auto: the voxel)")
      ->check(autoOrNumber(0.0, "m"))
      ->capture_default_str();
  cmd->add_option("--neighbours", s.neighbours, "points per normal / covariance")->capture_default_str();
  cmd->add_option("--ndt-resolution", s.ndt_resolution, "NDT cell size, m")->capture_default_str();
  cmd->add_flag("--planar", s.planar, "estimate x, y and yaw only");
  cmd->add_option("--min-range", opt->params.min_range, "drop points closer than this to the sensor, m")
      ->capture_default_str();
  cmd->add_option("--init", opt->params.init, "initial guess: a 4x4 row-major matrix file");
  cmd->add_option("--json", opt->json,
                  "write T_target_source (row-major), converged, iterations, fitness, time_ms");
  cmd->add_option("--out", opt->out, "write the source, aligned, as PCD");
  cmd->callback([opt] { runRegister(*opt); });
}

}  // namespace landscape::cli
