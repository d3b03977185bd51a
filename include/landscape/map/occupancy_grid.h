#pragma once
/// \file occupancy_grid.h  2D occupancy grids: ROS map_server PGM + YAML, the Wean Hall map.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace landscape {

/// \brief A 2D grid of occupancy probabilities. Cell (col, row) covers
/// [origin.x + col * res, origin.x + (col + 1) * res) x [origin.y + row * res, ...): row 0 is at
/// the bottom (y grows upwards), as in map_server's YAML `origin` (the lower-left pixel).
/// Values: P(occupied) in [0, 1], or kUnknown.
struct OccupancyGrid {
  static constexpr float kUnknown = -1.0f;

  double resolution = 0.05;                          ///< metres per cell
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< world position of cell (0, 0)'s corner
  int width = 0, height = 0;
  std::vector<float> cells;  ///< row-major, row 0 at the bottom

  OccupancyGrid() = default;
  OccupancyGrid(int width, int height, double resolution, Eigen::Vector2d origin, float fill = kUnknown);

  bool inside(int col, int row) const { return col >= 0 && row >= 0 && col < width && row < height; }
  float& at(int col, int row) { return cells[static_cast<std::size_t>(row) * width + col]; }
  float at(int col, int row) const { return cells[static_cast<std::size_t>(row) * width + col]; }
  /// The cell holding world point p (may be outside the grid).
  Eigen::Vector2i cellOf(const Eigen::Vector2d& p) const;
  Eigen::Vector2d centre(int col, int row) const {
    return origin + resolution * Eigen::Vector2d(col + 0.5, row + 0.5);
  }
  bool known(int col, int row) const { return at(col, row) >= 0.0f; }
};

/// \brief Distance (metres) from every cell to the nearest cell where `is_source(value)` holds
/// (chamfer 3x3 transform: within 8 % of the Euclidean distance); a large value when no source.
std::vector<float> distanceTransform(const OccupancyGrid& grid, const std::function<bool(float)>& is_source);

/// map_server thresholds (ROS defaults, as map_saver writes them).
constexpr double kOccupiedThresh = 0.65;
constexpr double kFreeThresh = 0.196;

/// Trinary class of a probability under map_server's thresholds.
enum class CellClass { Free, Occupied, Unknown };
CellClass classify(float p, double occupied_thresh = kOccupiedThresh, double free_thresh = kFreeThresh);

/// \brief Writes `base.pgm` (P5; occupied 0, free 254, unknown 205) and `base.yaml` (image,
/// resolution, origin [x, y, 0], negate 0, occupied_thresh, free_thresh), atomically.
void writeMapServer(const OccupancyGrid& grid, const std::string& base);

/// \brief Reads a map_server YAML (yaml-cpp: flow or block lists) and its image (PGM P5 or P2, or
/// PNG with colours averaged; `mode: trinary` or `scale`), as map_server does: p = (255 - v) / 255
/// (or v / 255 with negate), thresholded into
/// occupied 1, free 0, unknown (trinary) or kept (scale).
/// \throws InputError naming the file and line.
OccupancyGrid readMapServer(const std::string& yaml_path);

/// \brief Reads the CMU Wean Hall map (`wean.dat`, plain or gzip): values are P(free), -1 unknown.
/// Convention (the course's Python reader): x = column, y = 799 - line, 10 cm cells, origin 0.
OccupancyGrid readWeanMap(const std::string& path);

/// Reads either kind, chosen by extension (.yaml -> map_server, else Wean).
OccupancyGrid readOccupancyGrid(const std::string& path);

}  // namespace landscape
