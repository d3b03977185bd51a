#pragma once
/// \file image.h  A small RGB raster for the pictures the tools draw, written as PNG (libpng).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "landscape/map/occupancy_grid.h"

namespace landscape {

using Rgb = std::array<std::uint8_t, 3>;

/// \brief An RGB image, row 0 at the top.
class Image {
 public:
  Image(int width, int height, Rgb fill = {255, 255, 255});
  int width() const { return width_; }
  int height() const { return height_; }
  void set(int x, int y, Rgb c);
  Rgb get(int x, int y) const;
  /// A line of `thickness` pixels from (x0, y0) to (x1, y1) (Bresenham, clipped).
  void line(int x0, int y0, int x1, int y1, Rgb c, int thickness = 1);
  /// A filled disc.
  void disc(int cx, int cy, int radius, Rgb c);
  /// Writes a PNG atomically. \throws OutputError.
  void writePng(const std::string& path) const;

 private:
  int width_, height_;
  std::vector<std::uint8_t> pixels_;
};

/// \brief Draws an occupancy grid (occupied black, free white, unknown grey) and maps world
/// points into its pixels, `scale` pixels per cell.
class MapCanvas {
 public:
  MapCanvas(const OccupancyGrid& grid, int scale = 1);
  Image& image() { return image_; }
  /// Pixel of a world point.
  Eigen::Vector2i pixel(const Eigen::Vector2d& p) const;
  void polyline(const std::vector<Eigen::Vector2d>& points, Rgb c, int thickness = 1);
  void dot(const Eigen::Vector2d& p, int radius, Rgb c);
  /// An arrow of `length` metres from p along heading theta.
  void heading(const Eigen::Vector2d& p, double theta, double length, Rgb c);

 private:
  OccupancyGrid grid_meta_;  // geometry only (cells emptied)
  int scale_;
  Image image_;
};

/// \brief A top-down picture of a 3D map: each pixel of `metres_per_pixel` coloured by the height
/// of its highest kept point (blue low to yellow high, between the 2nd and 98th percentile of the
/// heights; white where nothing was kept), the removed points over them in red and the trajectory
/// in black. The extent is the kept points' and the trajectory's, the larger side at most
/// `max_pixels` (a coarser pixel when the map is larger).
Image topDownImage(const std::vector<Eigen::Vector3f>& kept, const std::vector<Eigen::Vector3f>& removed,
                   const std::vector<Eigen::Vector3f>& trajectory, double metres_per_pixel = 0.1,
                   int max_pixels = 2000);

}  // namespace landscape
