#pragma once
/// \file register_files.h  Rigid registration of two cloud files (`landscape register`): the
/// clouds read, their near points left out, the settings chosen from them, the source moved.

#include <optional>
#include <string>

#include "landscape/core/format.h"
#include "landscape/io/cloud_io.h"
#include "landscape/registration/registration.h"

namespace landscape {

struct RegisterFilesParams {
  Format format = Format::Auto;
  RegistrationParams registration = cloudRegistrationDefaults();  ///< voxel and huber from the two below
  std::optional<double> voxel;                                    ///< m; none: autoVoxel of the clouds
  std::optional<double> huber;                                    ///< m; none: the voxel
  double min_range = 0.0;  ///< m: points nearer their sensor are left out
  std::string init;        ///< a 4x4 row-major matrix file as the initial guess (none: identity)
};

struct RegisterFilesResult {
  RegistrationResult registration;
  RegistrationParams used;  ///< what it ran with
  Cloud aligned;            ///< the source cloud (every point) moved by T_target_source
};

/// \throws InputError naming the file of a bad cloud or initial guess.
RegisterFilesResult registerFiles(const std::string& source, const std::string& target,
                                  const RegisterFilesParams& params);

}  // namespace landscape
