#pragma once
/// \file point_types.h  The project's PCL point type: a point that remembers its beam.

#include <pcl/point_types.h>
#include <pcl/register_point_struct.h>

#include <cstdint>

namespace landscape {

// PCL_ADD_POINT4D is an anonymous struct in an anonymous union, as in PCL's own point types
// (a GNU extension that -Wpedantic reports; PCL's headers are system headers, this one is not).
#if defined(__clang__)
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wgnu-anonymous-struct"
#pragma clang diagnostic ignored "-Wnested-anon-types"
#endif
/// \brief A point that keeps the index of the beam (2D scans) or of the source point
/// (3D clouds) it came from, so per-point labels map back to beams.
struct EIGEN_ALIGN16 BeamPoint {
  PCL_ADD_POINT4D;     // x, y, z (+ padding)
  float intensity;     ///< remission when the format has one, else 0
  std::uint32_t beam;  ///< 0-based beam index within its scan
  PCL_MAKE_ALIGNED_OPERATOR_NEW
};
#if defined(__clang__)
#pragma clang diagnostic pop
#endif

}  // namespace landscape

POINT_CLOUD_REGISTER_POINT_STRUCT(landscape::BeamPoint,
                                  (float, x, x)(float, y, y)(float, z, z)(float, intensity,
                                                                          intensity)(std::uint32_t, beam,
                                                                                     beam))
