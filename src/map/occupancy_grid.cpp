#include "landscape/map/occupancy_grid.h"

#include <png.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/atomic_output.h"
#include "core/line_source.h"
#include "landscape/core/error.h"

namespace landscape {
namespace fs = std::filesystem;

OccupancyGrid::OccupancyGrid(int w, int h, double res, Eigen::Vector2d o, float fill)
    : resolution(res),
      origin(std::move(o)),
      width(w),
      height(h),
      cells(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), fill) {}

Eigen::Vector2i OccupancyGrid::cellOf(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d q = (p - origin) / resolution;
  return {static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y()))};
}

std::vector<float> distanceTransform(const OccupancyGrid& grid, const std::function<bool(float)>& is_source) {
  const int W = grid.width, H = grid.height;
  const float inf = 1e9f;
  std::vector<float> d(grid.cells.size());
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = is_source(grid.cells[i]) ? 0.0f : inf;
  const float a = 1.0f, b = static_cast<float>(std::sqrt(2.0));
  auto idx = [W](int c, int r) { return static_cast<std::size_t>(r) * W + c; };
  for (int r = 0; r < H; ++r)  // forward pass
    for (int c = 0; c < W; ++c) {
      float& v = d[idx(c, r)];
      if (c > 0) v = std::min(v, d[idx(c - 1, r)] + a);
      if (r > 0) v = std::min(v, d[idx(c, r - 1)] + a);
      if (c > 0 && r > 0) v = std::min(v, d[idx(c - 1, r - 1)] + b);
      if (c + 1 < W && r > 0) v = std::min(v, d[idx(c + 1, r - 1)] + b);
    }
  for (int r = H - 1; r >= 0; --r)  // backward pass
    for (int c = W - 1; c >= 0; --c) {
      float& v = d[idx(c, r)];
      if (c + 1 < W) v = std::min(v, d[idx(c + 1, r)] + a);
      if (r + 1 < H) v = std::min(v, d[idx(c, r + 1)] + a);
      if (c + 1 < W && r + 1 < H) v = std::min(v, d[idx(c + 1, r + 1)] + b);
      if (c > 0 && r + 1 < H) v = std::min(v, d[idx(c - 1, r + 1)] + b);
    }
  for (auto& v : d) v = v >= inf ? inf : v * static_cast<float>(grid.resolution);
  return d;
}

CellClass classify(float p, double occupied_thresh, double free_thresh) {
  if (p < 0.0f) return CellClass::Unknown;
  if (p > occupied_thresh) return CellClass::Occupied;
  if (p < free_thresh) return CellClass::Free;
  return CellClass::Unknown;
}

void writeMapServer(const OccupancyGrid& grid, const std::string& base) {
  const std::string pgm_path = base + ".pgm", yaml_path = base + ".yaml";
  std::string pgm = "P5\n# landscape-slam occupancy map\n" + std::to_string(grid.width) + " " +
                    std::to_string(grid.height) + "\n255\n";
  const std::size_t header = pgm.size();
  pgm.resize(header + grid.cells.size());
  for (int row = 0; row < grid.height; ++row) {
    const int image_row = grid.height - 1 - row;  // PGM rows go top to bottom
    for (int col = 0; col < grid.width; ++col) {
      const CellClass c = classify(grid.at(col, row));
      const unsigned char v = c == CellClass::Occupied ? 0 : c == CellClass::Free ? 254 : 205;
      pgm[header + static_cast<std::size_t>(image_row) * grid.width + col] = static_cast<char>(v);
    }
  }
  std::ostringstream yaml;
  yaml.precision(10);
  yaml << "image: " << fs::path(pgm_path).filename().string() << "\n"
       << "mode: trinary\n"
       << "resolution: " << grid.resolution << "\n"
       << "origin: [" << grid.origin.x() << ", " << grid.origin.y() << ", 0.0]\n"
       << "negate: 0\n"
       << "occupied_thresh: " << kOccupiedThresh << "\n"
       << "free_thresh: " << kFreeThresh << "\n";
  writeTextAtomic(pgm_path, pgm);
  writeTextAtomic(yaml_path, yaml.str());
}

namespace {

struct MapYaml {
  std::string image;
  double resolution = 0.0;
  double origin[3] = {0, 0, 0};
  bool negate = false;
  double occupied_thresh = kOccupiedThresh, free_thresh = kFreeThresh;
  std::string mode = "trinary";
  bool has_image = false, has_resolution = false, has_origin = false;
};

/// Largest map YAML read (bytes): a map_server YAML is a few lines.
constexpr std::uintmax_t kMaxMapYamlBytes = 1 << 20;

/// A scalar of the YAML as a number, or an InputError naming the line.
double yamlNumber(const YAML::Node& node, const std::string& path, const char* key) {
  try {
    const double v = node.as<double>();
    if (!std::isfinite(v)) throw YAML::Exception(node.Mark(), "not finite");
    return v;
  } catch (const YAML::Exception&) {
    throw InputError(path, static_cast<std::size_t>(node.Mark().line + 1),
                     std::string(key) + " is not a number");
  }
}

/// The map_server YAML (read with yaml-cpp: flow or block lists, quotes, comments).
MapYaml parseYaml(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path, 0, "cannot open: not a regular file");
  if (fs::file_size(path, ec) > kMaxMapYamlBytes) throw InputError(path, 0, "a map YAML of more than 1 MiB");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw InputError(path, static_cast<std::size_t>(e.mark.line + 1), "not YAML: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(path, 0, "a map YAML is a mapping of keys (image, resolution, origin)");
  MapYaml y;
  const auto line = [](const YAML::Node& n) { return static_cast<std::size_t>(n.Mark().line + 1); };
  if (const YAML::Node image = root["image"]) {
    if (!image.IsScalar()) throw InputError(path, line(image), "image must be a file name");
    y.image = image.as<std::string>();
    y.has_image = true;
  }
  if (const YAML::Node resolution = root["resolution"]) {
    y.resolution = yamlNumber(resolution, path, "resolution");
    if (y.resolution <= 0.0) throw InputError(path, line(resolution), "resolution must be positive");
    y.has_resolution = true;
  }
  if (const YAML::Node origin = root["origin"]) {
    if (!origin.IsSequence() || origin.size() != 3)
      throw InputError(path, line(origin), "origin must be [x, y, yaw]");
    for (std::size_t i = 0; i < 3; ++i) y.origin[i] = yamlNumber(origin[i], path, "origin");
    y.has_origin = true;
  }
  if (const YAML::Node negate = root["negate"]) y.negate = yamlNumber(negate, path, "negate") != 0.0;
  if (const YAML::Node occupied = root["occupied_thresh"])
    y.occupied_thresh = yamlNumber(occupied, path, "occupied_thresh");
  if (const YAML::Node free = root["free_thresh"]) y.free_thresh = yamlNumber(free, path, "free_thresh");
  if (const YAML::Node mode = root["mode"]) {
    y.mode = mode.IsScalar() ? mode.as<std::string>() : std::string();
    if (y.mode != "trinary" && y.mode != "scale")
      throw InputError(path, line(mode), "mode '" + y.mode + "' not supported (trinary, scale)");
  }
  if (!y.has_image || !y.has_resolution || !y.has_origin)
    throw InputError(path, 0, "map YAML needs image, resolution and origin");
  if (y.origin[2] != 0.0) throw InputError(path, 0, "rotated map origins (yaw != 0) are not supported");
  return y;
}

/// Largest map image read (pixels), PNG or PGM.
constexpr double kMaxMapPixels = 1e8;

/// Reads a PNG into 8-bit values, top row first: colours averaged, as map_server does.
std::vector<unsigned char> readPng(const std::string& path, int& width, int& height) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path, 0, "the map image is not a regular file");
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str()))
    throw InputError(path, 0, std::string("not a readable PNG: ") + image.message);
  if (image.width == 0 || image.height == 0 ||
      static_cast<double>(image.width) * image.height > kMaxMapPixels) {
    png_image_free(&image);
    throw InputError(path, 0, "PNG size out of range");
  }
  image.format = PNG_FORMAT_RGB;
  std::vector<unsigned char> rgb(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, rgb.data(), 0, nullptr)) {
    png_image_free(&image);
    throw InputError(path, 0, std::string("PNG pixel data unreadable: ") + image.message);
  }
  width = static_cast<int>(image.width);
  height = static_cast<int>(image.height);
  std::vector<unsigned char> pixels(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
  for (std::size_t i = 0; i < pixels.size(); ++i)
    pixels[i] = static_cast<unsigned char>((rgb[3 * i] + rgb[3 * i + 1] + rgb[3 * i + 2] + 1) / 3);
  return pixels;
}

/// Reads a P5 or P2 PGM into 8-bit values, top row first.
std::vector<unsigned char> readPgm(const std::string& path, int& width, int& height) {
  // a regular file only, whose size bounds what the header may ask for: `image: /dev/zero` read
  // forever and a header of 100000 x 100000 allocated 10 GB before a pixel was read (issue #21)
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path, 0, "the map image is not a regular file");
  const auto file_bytes = static_cast<double>(fs::file_size(path, ec));
  if (ec) throw InputError(path, 0, "cannot read the map image's size: " + ec.message());
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open the map image");
  std::string magic;
  in >> magic;
  if (magic != "P5" && magic != "P2")
    throw InputError(path, 1, "not a PGM image (magic '" + magic.substr(0, 4) + "')");
  auto next = [&]() {
    for (;;) {
      in >> std::ws;
      if (in.peek() == '#') {
        std::string comment;
        std::getline(in, comment);
        continue;
      }
      long v = -1;
      if (!(in >> v) || v < 0) throw InputError(path, 0, "malformed PGM header");
      return v;
    }
  };
  const long w = next(), h = next(), maxval = next();
  if (w <= 0 || h <= 0 || w > 100000 || h > 100000) throw InputError(path, 0, "PGM size out of range");
  if (maxval <= 0 || maxval > 255) throw InputError(path, 0, "PGM maxval must be 1..255");
  // P5: a byte a pixel; P2: at least a digit and a separator
  if (static_cast<double>(w) * static_cast<double>(h) * (magic == "P5" ? 1.0 : 2.0) > file_bytes)
    throw InputError(path, 0,
                     "PGM size " + std::to_string(w) + " x " + std::to_string(h) +
                         " needs more pixels than the file holds (truncated?)");
  width = static_cast<int>(w);
  height = static_cast<int>(h);
  std::vector<unsigned char> pixels(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  if (magic == "P5") {
    in.get();  // the single whitespace after maxval
    in.read(reinterpret_cast<char*>(pixels.data()), static_cast<std::streamsize>(pixels.size()));
    if (in.gcount() != static_cast<std::streamsize>(pixels.size()))
      throw InputError(path, 0, "PGM pixel data truncated");
  } else {
    for (auto& p : pixels) {
      long v;
      if (!(in >> v) || v < 0 || v > maxval)
        throw InputError(path, 0, "PGM pixel data truncated or malformed");
      p = static_cast<unsigned char>(v * 255 / maxval);
    }
  }
  return pixels;
}

}  // namespace

OccupancyGrid readMapServer(const std::string& yaml_path) {
  const MapYaml y = parseYaml(yaml_path);
  fs::path image(y.image);
  if (image.is_relative()) image = fs::path(yaml_path).parent_path() / image;
  int w = 0, h = 0;
  std::string head(8, '\0');
  std::ifstream(image, std::ios::binary).read(&head[0], 8);
  const bool png = head.compare(0, 4, "\x89PNG") == 0;
  const auto pixels = png ? readPng(image.string(), w, h) : readPgm(image.string(), w, h);
  OccupancyGrid grid(w, h, y.resolution, {y.origin[0], y.origin[1]});
  for (int image_row = 0; image_row < h; ++image_row) {
    for (int col = 0; col < w; ++col) {
      const double v = pixels[static_cast<std::size_t>(image_row) * w + col];
      const double p = y.negate ? v / 255.0 : (255.0 - v) / 255.0;
      float value;
      if (y.mode == "scale")
        value = static_cast<float>(p);
      else
        value = p > y.occupied_thresh ? 1.0f : p < y.free_thresh ? 0.0f : OccupancyGrid::kUnknown;
      grid.at(col, h - 1 - image_row) = value;
    }
  }
  return grid;
}

OccupancyGrid readWeanMap(const std::string& path) {
  LineSource source(path);
  std::vector<std::string_view> fields;
  std::string_view line;
  int size_x = 0, size_y = 0;
  double resolution_cm = 0.0;
  // Header: "robot_specifications->global_mapsize_x 8000" ... then "global_map[0]: 800 800".
  while (source.next(line)) {
    splitFields(line, fields);
    if (fields.empty()) continue;
    if (fields[0].rfind("global_map[0]", 0) == 0) {
      if (fields.size() != 3) throw InputError(path, source.lineNumber(), "expected 'global_map[0]: W H'");
      size_x = static_cast<int>(parseCount(fields[1], source, "map width"));
      size_y = static_cast<int>(parseCount(fields[2], source, "map height"));
      break;
    }
    if (fields.size() == 2 && fields[0].find("resolution") != std::string_view::npos)
      resolution_cm = parseNumber(fields[1], source, "resolution");
  }
  if (size_x <= 0 || size_y <= 0 || size_x > 100000 || size_y > 100000)
    throw InputError(path, source.lineNumber(), "no valid 'global_map[0]: W H' line (not a Wean map?)");
  if (resolution_cm <= 0.0) resolution_cm = 10.0;
  // size_x lines of size_y values; line index l, column c -> x = c, y = (lines - 1) - l.
  const int lines = size_x, columns = size_y;
  OccupancyGrid grid(columns, lines, resolution_cm / 100.0, Eigen::Vector2d::Zero());
  for (int l = 0; l < lines; ++l) {
    if (!source.next(line))
      throw InputError(path, source.lineNumber(),
                       "map ends after " + std::to_string(l) + " of " + std::to_string(lines) + " lines");
    splitFields(line, fields);
    if (static_cast<int>(fields.size()) != columns)
      throw InputError(
          path, source.lineNumber(),
          "map line has " + std::to_string(fields.size()) + " values, expected " + std::to_string(columns));
    for (int c = 0; c < columns; ++c) {
      const double p_free = parseNumber(fields[c], source, "cell");
      if (p_free > 1.0 || (p_free < 0.0 && p_free != -1.0))
        throw InputError(path, source.lineNumber(), "cell value outside [0, 1] and not -1");
      grid.at(c, lines - 1 - l) = p_free < 0.0 ? OccupancyGrid::kUnknown : static_cast<float>(1.0 - p_free);
    }
  }
  return grid;
}

OccupancyGrid readOccupancyGrid(const std::string& path) {
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".yaml" || ext == ".yml") return readMapServer(path);
  return readWeanMap(path);
}

}  // namespace landscape
