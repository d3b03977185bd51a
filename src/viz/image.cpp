#include "landscape/viz/image.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "core/atomic_output.h"
#include "landscape/core/error.h"

namespace landscape {

Image::Image(int width, int height, Rgb fill)
    : width_(width), height_(height), pixels_(static_cast<std::size_t>(width) * height * 3) {
  for (std::size_t i = 0; i < pixels_.size(); i += 3) {
    pixels_[i] = fill[0];
    pixels_[i + 1] = fill[1];
    pixels_[i + 2] = fill[2];
  }
}

void Image::set(int x, int y, Rgb c) {
  if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
  const std::size_t i = (static_cast<std::size_t>(y) * width_ + x) * 3;
  pixels_[i] = c[0];
  pixels_[i + 1] = c[1];
  pixels_[i + 2] = c[2];
}

Rgb Image::get(int x, int y) const {
  const std::size_t i = (static_cast<std::size_t>(y) * width_ + x) * 3;
  return {pixels_[i], pixels_[i + 1], pixels_[i + 2]};
}

void Image::line(int x0, int y0, int x1, int y1, Rgb c, int thickness) {
  const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
  const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  for (int guard = 0; guard < 100000; ++guard) {
    if (thickness <= 1)
      set(x0, y0, c);
    else
      disc(x0, y0, thickness / 2, c);
    if (x0 == x1 && y0 == y1) break;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x0 += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y0 += sy;
    }
  }
}

void Image::disc(int cx, int cy, int radius, Rgb c) {
  for (int y = -radius; y <= radius; ++y)
    for (int x = -radius; x <= radius; ++x)
      if (x * x + y * y <= radius * radius) set(cx + x, cy + y, c);
}

void Image::writePng(const std::string& path) const {
  AtomicFile file(path);
  FILE* fp = std::fopen(file.temporaryPath().c_str(), "wb");
  if (fp == nullptr) throw OutputError(path, "cannot create PNG");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (png == nullptr || info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(fp);
    throw OutputError(path, "PNG encoding failed");
  }
  png_init_io(png, fp);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width_), static_cast<png_uint_32>(height_), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < height_; ++y)
    png_write_row(png, const_cast<png_bytep>(pixels_.data() + static_cast<std::size_t>(y) * width_ * 3));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  const bool ok = std::fflush(fp) == 0 && !std::ferror(fp);
  if (std::fclose(fp) != 0 || !ok) throw OutputError(path, "write failed (disk full?)");
  file.commit();
}

MapCanvas::MapCanvas(const OccupancyGrid& grid, int scale)
    : scale_(scale), image_(grid.width * scale, grid.height * scale) {
  grid_meta_.resolution = grid.resolution;
  grid_meta_.origin = grid.origin;
  grid_meta_.width = grid.width;
  grid_meta_.height = grid.height;
  for (int row = 0; row < grid.height; ++row) {
    for (int col = 0; col < grid.width; ++col) {
      const CellClass c = classify(grid.at(col, row));
      const Rgb colour = c == CellClass::Occupied ? Rgb{0, 0, 0}
                         : c == CellClass::Free   ? Rgb{255, 255, 255}
                                                  : Rgb{200, 200, 200};
      if (colour == Rgb{255, 255, 255}) continue;
      for (int dy = 0; dy < scale; ++dy)
        for (int dx = 0; dx < scale; ++dx)
          image_.set(col * scale + dx, (grid.height - 1 - row) * scale + dy, colour);
    }
  }
}

Eigen::Vector2i MapCanvas::pixel(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d q = (p - grid_meta_.origin) / grid_meta_.resolution * scale_;
  return {static_cast<int>(std::floor(q.x())),
          static_cast<int>(std::floor(grid_meta_.height * scale_ - q.y()))};
}

void MapCanvas::polyline(const std::vector<Eigen::Vector2d>& points, Rgb c, int thickness) {
  for (std::size_t i = 1; i < points.size(); ++i) {
    const auto a = pixel(points[i - 1]), b = pixel(points[i]);
    image_.line(a.x(), a.y(), b.x(), b.y(), c, thickness);
  }
}

void MapCanvas::dot(const Eigen::Vector2d& p, int radius, Rgb c) {
  const auto q = pixel(p);
  image_.disc(q.x(), q.y(), radius, c);
}

void MapCanvas::heading(const Eigen::Vector2d& p, double theta, double length, Rgb c) {
  const auto a = pixel(p), b = pixel(p + length * Eigen::Vector2d(std::cos(theta), std::sin(theta)));
  image_.line(a.x(), a.y(), b.x(), b.y(), c, 2);
}

namespace {

/// Blue (0) through green to yellow (1): the heights of a top-down map.
Rgb heightColour(double t) {
  t = std::clamp(t, 0.0, 1.0);
  const auto channel = [](double v) {
    return static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(v, 0.0, 1.0)));
  };
  return {channel(2.0 * t - 1.0), channel(0.25 + 0.75 * t), channel(0.9 - 0.9 * t)};
}

/// The q-quantile of `values` (0 for none).
float quantile(std::vector<float> values, double q) {
  if (values.empty()) return 0.0f;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

}  // namespace

Image topDownImage(const std::vector<Eigen::Vector3f>& kept, const std::vector<Eigen::Vector3f>& removed,
                   const std::vector<Eigen::Vector3f>& trajectory, double metres_per_pixel, int max_pixels) {
  Eigen::Vector2f lo(std::numeric_limits<float>::max(), std::numeric_limits<float>::max());
  Eigen::Vector2f hi = -lo;
  for (const auto* points : {&kept, &trajectory})
    for (const auto& p : *points) {
      lo = lo.cwiseMin(p.head<2>());
      hi = hi.cwiseMax(p.head<2>());
    }
  if (!(lo.x() <= hi.x())) lo = hi = Eigen::Vector2f::Zero();
  const double extent = std::max<double>({hi.x() - lo.x(), hi.y() - lo.y(), metres_per_pixel});
  const double pixel = std::max(metres_per_pixel, extent / std::max(max_pixels - 1, 1));
  const int width = static_cast<int>((hi.x() - lo.x()) / pixel) + 1;
  const int height = static_cast<int>((hi.y() - lo.y()) / pixel) + 1;
  Image image(width, height);
  // +y up: row 0 is the largest y
  const auto at = [&](const Eigen::Vector3f& p) {
    return Eigen::Vector2i(static_cast<int>(std::floor((p.x() - lo.x()) / pixel)),
                           height - 1 - static_cast<int>(std::floor((p.y() - lo.y()) / pixel)));
  };
  std::vector<float> top(static_cast<std::size_t>(width) * static_cast<std::size_t>(height),
                         -std::numeric_limits<float>::infinity());
  std::vector<float> heights;
  heights.reserve(kept.size());
  for (const auto& p : kept) {
    const Eigen::Vector2i q = at(p);
    if (q.x() < 0 || q.y() < 0 || q.x() >= width || q.y() >= height) continue;
    float& z = top[static_cast<std::size_t>(q.y()) * static_cast<std::size_t>(width) +
                   static_cast<std::size_t>(q.x())];
    z = std::max(z, p.z());
    heights.push_back(p.z());
  }
  const float z_lo = quantile(heights, 0.02), z_hi = quantile(heights, 0.98);
  const float z_span = std::max(z_hi - z_lo, 1e-3f);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const float z =
          top[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)];
      if (std::isfinite(z)) image.set(x, y, heightColour((z - z_lo) / z_span));
    }
  for (const auto& p : removed) {
    const Eigen::Vector2i q = at(p);
    image.set(q.x(), q.y(), {220, 0, 0});
  }
  for (std::size_t i = 1; i < trajectory.size(); ++i) {
    const Eigen::Vector2i a = at(trajectory[i - 1]), b = at(trajectory[i]);
    image.line(a.x(), a.y(), b.x(), b.y(), {0, 0, 0}, 2);
  }
  if (!trajectory.empty()) {
    const Eigen::Vector2i a = at(trajectory.front());
    image.disc(a.x(), a.y(), 3, {0, 0, 0});
  }
  return image;
}

}  // namespace landscape
