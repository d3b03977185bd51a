#pragma once
/// \file point_types.h  The project's PCL point type: a point that remembers its beam.

#include <pcl/point_types.h>
#include <pcl/register_point_struct.h>

#include <cstdint>

namespace landscape {

/// \brief A point that keeps the index of the beam (2D scans) or of the source point
/// (3D clouds) it came from, so per-point labels map back to beams.
struct EIGEN_ALIGN16 BeamPoint {
  PCL_ADD_POINT4D;     // x, y, z (+ padding)
  float intensity;     ///< remission when the format has one, else 0
  std::uint32_t beam;  ///< 0-based beam index within its scan
  PCL_MAKE_ALIGNED_OPERATOR_NEW
};

}  // namespace landscape

POINT_CLOUD_REGISTER_POINT_STRUCT(landscape::BeamPoint,
                                  (float, x, x)(float, y, y)(float, z, z)(float, intensity,
                                                                          intensity)(std::uint32_t, beam,
                                                                                     beam))
