#pragma once
/// \file cloud_io.h  Single-cloud readers (PCD, PLY, CSV, KITTI) and PCD/cloud writers.

#include <pcl/point_cloud.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "landscape/core/format.h"
#include "landscape/core/point_types.h"

namespace landscape {

using Cloud = pcl::PointCloud<BeamPoint>;

/// \brief Loads one cloud. `beam` is the point's index in the file; `sensor_origin_` /
/// `sensor_orientation_` come from the PCD VIEWPOINT (identity for other formats).
/// `has_intensity`, when given, is set to whether the file has an intensity field.
/// \throws InputError on a missing, malformed or non-finite input.
Cloud loadCloud(const std::string& path, Format format = Format::Auto, bool* has_intensity = nullptr);

/// \brief CSV: `x,y,z[,...]` rows, with or without a header naming the columns (x, y, z are
/// then found by name), comma or whitespace separated.
Cloud loadCsvCloud(const std::string& path, bool* has_intensity = nullptr);

/// \brief KITTI velodyne `.bin`: little-endian float32 records (x, y, z, reflectance).
Cloud loadKittiCloud(const std::string& path);

/// \brief SemanticKITTI `.label`: one little-endian uint32 per point; semantic class is
/// `label & 0xFFFF`, instance `label >> 16`. \throws InputError when the count differs from
/// `expected_points` (pass 0 to skip the check).
std::vector<std::uint32_t> loadKittiLabels(const std::string& path, std::size_t expected_points);

/// True for SemanticKITTI's moving classes (252-259).
inline bool isMovingKittiClass(std::uint32_t label) {
  const std::uint32_t semantic = label & 0xFFFFu;
  return semantic >= 252 && semantic <= 259;
}

/// \brief The frame files of a sequence folder: those in `folder`/`sub` (`sub` empty: the folder
/// itself) whose extension is one of `extensions`, sorted by name (DynamicMap: "pcd", {".pcd"}).
/// \throws InputError when there are none.
std::vector<std::string> listSequenceFrames(const std::string& folder, const std::string& sub,
                                            const std::vector<std::string>& extensions);

/// \brief Writes a binary PCD atomically (temporary file, then rename); VIEWPOINT is the
/// cloud's sensor pose. \throws OutputError when it cannot be written.
void savePcdAtomic(const std::string& path, const Cloud& cloud);

/// \brief The KTH DynamicMap benchmark's frame of a sensor-frame cloud: its points moved by its
/// own pose (VIEWPOINT) into the world, the pose kept as the rays' origin.
Cloud inWorldFrame(const Cloud& sensor_frame);
/// The cloud's sensor pose in the common frame: VIEWPOINT (sensor_origin_, sensor_orientation_).
Eigen::Isometry3d sensorPose(const Cloud& cloud);
/// \brief The inverse: world-frame points moved into the sensor frame of the cloud's pose,
/// p_s = R^T (p_w - t), in place.
void intoSensorFrame(Cloud& world_frame);

}  // namespace landscape
