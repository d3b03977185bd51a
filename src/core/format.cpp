#include "landscape/core/format.h"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string_view>

#include "core/name_table.h"
#include "landscape/core/error.h"

namespace landscape {
namespace fs = std::filesystem;

namespace {
const NameTable<Format>& formatTable() {
  static const NameTable<Format> table = {{Format::Auto, "auto"},
                                          {Format::Cmu, "cmu"},
                                          {Format::Carmen, "carmen"},
                                          {Format::Dpslam, "dpslam"},
                                          {Format::RosBag, "bag"},
                                          {Format::Pcd, "pcd"},
                                          {Format::Ply, "ply"},
                                          {Format::Csv, "csv"},
                                          {Format::Kitti, "kitti"},
                                          {Format::DynamicMap, "dynamicmap"},
                                          {Format::KittiSequence, "kitti-sequence"},
                                          {Format::CloudFolder, "cloud-folder"}};
  return table;
}

/// The first bytes of the file, decompressed when it is gzip.
std::string readHead(const std::string& path, std::size_t bytes) {
  gzFile gz = gzopen(path.c_str(), "rb");
  if (gz == nullptr) throw InputError(path, 0, "cannot open: " + std::string(std::strerror(errno)));
  std::string head(bytes, '\0');
  const int n = gzread(gz, head.data(), static_cast<unsigned>(bytes));
  gzclose(gz);
  head.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  return head;
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return std::tolower(c); });
  return out;
}

bool startsWith(std::string_view s, std::string_view prefix) { return s.substr(0, prefix.size()) == prefix; }

/// First word of each of the first lines that are not blank.
std::vector<std::string> firstWords(const std::string& head) {
  std::vector<std::string> words;
  std::size_t pos = 0;
  while (pos < head.size() && words.size() < 50) {
    std::size_t end = head.find('\n', pos);
    if (end == std::string::npos) end = head.size();
    std::string_view line(head.data() + pos, end - pos);
    const std::size_t a = line.find_first_not_of(" \t\r");
    if (a != std::string_view::npos) {
      const std::size_t b = line.find_first_of(" \t\r,", a);
      words.emplace_back(line.substr(a, b == std::string_view::npos ? std::string_view::npos : b - a));
    }
    pos = end + 1;
  }
  return words;
}

bool looksNumeric(const std::string& w) {
  return !w.empty() &&
         (std::isdigit(static_cast<unsigned char>(w[0])) || w[0] == '-' || w[0] == '+' || w[0] == '.');
}

Format detectText(const std::string& path, const std::string& head) {
  if (startsWith(head, "ply")) return Format::Ply;
  const auto words = firstWords(head);
  for (const auto& w : words) {
    const std::string k = lower(w);
    if (k == "version" || k == "fields") return Format::Pcd;  // PCD header lines
    if (k.rfind("#", 0) == 0) {
      if (head.find(".PCD") != std::string::npos && startsWith(head, "#")) return Format::Pcd;
      continue;  // CARMEN comment
    }
    if (w == "L" || w == "O") return Format::Cmu;
    if (k == "odometry" || k == "laser") return Format::Dpslam;
    if (k == "flaser" || k == "rlaser" || k == "odom" || k == "param" || k == "robotlaser1" || k == "sync" ||
        k == "truepos" || k == "neff")
      return Format::Carmen;
    if (looksNumeric(w) || k == "x") return Format::Csv;
    const std::size_t first_line_end = head.find('\n');
    if (head.substr(0, first_line_end).find(',') != std::string::npos) return Format::Csv;  // a named header
    break;
  }
  throw InputError(path, 0,
                   "unknown format (not a CMU, CARMEN, DP-SLAM, PCD, PLY, CSV or KITTI file); use --format");
}
}  // namespace

std::string formatName(Format format) { return nameIn(formatTable(), format, "unknown"); }

std::vector<std::string> formatNames() { return namesIn(formatTable()); }

Format parseFormat(const std::string& name) { return valueIn(formatTable(), lower(name), "format", name); }

bool isLaserLog(Format format) {
  return format == Format::Cmu || format == Format::Carmen || format == Format::Dpslam ||
         format == Format::RosBag;
}

bool isSequence(Format format) {
  return format == Format::DynamicMap || format == Format::KittiSequence || format == Format::CloudFolder;
}

Format detectFormat(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw InputError(path, 0, "cannot open: no such file or folder");
  if (fs::is_directory(st)) {
    if (fs::is_directory(fs::path(path) / "pcd")) return Format::DynamicMap;
    if (fs::is_directory(fs::path(path) / "velodyne")) return Format::KittiSequence;
    if (fs::is_regular_file(fs::path(path) / "trajectory.tum")) return Format::CloudFolder;
    if (fs::is_regular_file(fs::path(path) / "metadata.yaml"))
      throw InputError(
          path, 0,
          "a ROS 2 bag (rosbag2): not read, Debian 12 ships no rosbag2 library; convert it to a ROS 1 bag");
    throw InputError(path, 0,
                     "folder is no sequence: expected pcd/ (DynamicMap), velodyne/ + poses.txt (KITTI) or "
                     "clouds with trajectory.tum");
  }
  // a pipe or device would lose the bytes read to detect its format (issue #21, case 9: the
  // reader then began mid-stream and blamed record '123')
  if (fs::is_fifo(st) || fs::is_character_file(st) || fs::is_socket(st))
    throw InputError(path, 0,
                     "a pipe or device: its format cannot be detected without consuming it; give --format");
  const std::string head = readHead(path, 4096);
  if (head.empty()) throw InputError(path, 0, "empty file");
  if (startsWith(head, "#ROSBAG V2.0")) return Format::RosBag;
  if (startsWith(head, "\x89MCAP") || startsWith(head, "SQLite format 3"))
    throw InputError(path, 0,
                     "a ROS 2 bag file (MCAP or SQLite): not read, Debian 12 ships no rosbag2 library");
  if (startsWith(head, "#ROSBAG"))
    throw InputError(path, 0, "a ROS bag of a version other than 2.0 (ROS 1): not read");
  const bool binary = std::any_of(head.begin(), head.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return u == 0 || (u < 32 && c != '\n' && c != '\r' && c != '\t');
  });
  if (binary) {
    if (startsWith(head, "ply")) return Format::Ply;
    if (startsWith(head, "# .PCD") || startsWith(head, "VERSION")) return Format::Pcd;
    if (fs::path(path).extension() == ".bin") return Format::Kitti;
    throw InputError(path, 0,
                     "unknown binary format (KITTI clouds need the .bin extension or --format kitti)");
  }
  return detectText(path, head);
}

}  // namespace landscape
