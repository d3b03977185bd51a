#pragma once
/// \file format.h  The input formats and their detection from content.

#include <string>
#include <vector>

namespace landscape {

enum class Format {
  Auto,           ///< detect from the content
  Cmu,            ///< CMU 16-833 log (`O` / `L` lines, centimetres)
  Carmen,         ///< CARMEN log (FLASER, RLASER, ROBOTLASER1, ODOM, PARAM), plain or gzip
  Dpslam,         ///< DP-SLAM log (`Odometry` / `Laser`)
  RosBag,         ///< ROS 1 bag (`#ROSBAG V2.0`): LaserScan + Odometry or /tf
  Pcd,            ///< one PCD cloud
  Ply,            ///< one PLY cloud
  Csv,            ///< one cloud as x,y,z text rows
  Kitti,          ///< one KITTI velodyne `.bin` cloud (+ SemanticKITTI `.label`)
  DynamicMap,     ///< a folder `pcd/NNNNNN.pcd` (KTH DynamicMap benchmark), pose in VIEWPOINT
  KittiSequence,  ///< a KITTI sequence folder: `velodyne/NNNNNN.bin`, `poses.txt` (+ `calib.txt`, `labels/`)
  CloudFolder,    ///< a folder of `.pcd` / `.ply` clouds (name order) with `trajectory.tum`, one pose a cloud
};

/// The name used on the command line and in JSON ("cmu", "carmen", ...).
std::string formatName(Format format);
/// Every name formatName() returns, in enum order, "auto" first.
std::vector<std::string> formatNames();
/// Inverse of formatName(). \throws std::invalid_argument for an unknown name.
Format parseFormat(const std::string& name);
/// True for the 2D laser log formats (a stream of Scans).
bool isLaserLog(Format format);
/// True for the folders of 3D frames with their poses (DynamicMap, KITTI sequence, cloud folder).
bool isSequence(Format format);

/// \brief Detects the format of `path` from its content (gzip is looked through).
/// Folders: DynamicMap when they hold `pcd/`, a KITTI sequence when `velodyne/`, a cloud folder
/// when `trajectory.tum`. The extension only breaks ties
/// (`.bin` for KITTI, whose content has no signature).
/// \throws InputError for a missing or empty file or an unrecognised content.
Format detectFormat(const std::string& path);

}  // namespace landscape
