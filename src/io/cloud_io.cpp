#include "landscape/io/cloud_io.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include "core/atomic_output.h"
#include "core/line_source.h"
#include "landscape/core/error.h"

namespace landscape {
namespace fs = std::filesystem;

namespace {

void setFlat(Cloud& cloud);

void finishCloud(Cloud& cloud) {
  for (std::size_t i = 0; i < cloud.size(); ++i) cloud[i].beam = static_cast<std::uint32_t>(i);
  setFlat(cloud);
}

void setFlat(Cloud& cloud) {
  cloud.width = static_cast<std::uint32_t>(cloud.size());
  cloud.height = 1;
  cloud.is_dense = true;
}

void requireFinite(const Cloud& cloud, const std::string& path) {
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw InputError(path, 0, "point " + std::to_string(i) + " has a non-finite coordinate");
  }
}

bool hasField(const pcl::PCLPointCloud2& blob, const std::string& name) {
  return std::any_of(blob.fields.begin(), blob.fields.end(),
                     [&](const pcl::PCLPointField& f) { return f.name == name; });
}

/// Copies a PCL cloud of type P into BeamPoint (intensity 0 when P has none).
template <typename P>
Cloud fromBlob(const pcl::PCLPointCloud2& blob) {
  pcl::PointCloud<P> in;
  // pcl::fromPCLPointCloud2 takes &cloud[0] of an empty cloud (undefined behaviour, found by fuzz_ply)
  if (static_cast<std::size_t>(blob.width) * blob.height == 0 || blob.data.empty()) return Cloud();
  pcl::fromPCLPointCloud2(blob, in);
  Cloud cloud;
  cloud.resize(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    cloud[i].x = in[i].x;
    cloud[i].y = in[i].y;
    cloud[i].z = in[i].z;
    if constexpr (pcl::traits::has_field<P, pcl::fields::intensity>::value)
      cloud[i].intensity = in[i].intensity;
    else
      cloud[i].intensity = 0.0f;
  }
  return cloud;
}

/// Checks a PCD header before PCL's reader sees the file: PCL dereferences null pointers on
/// headers without FIELDS or DATA and on empty files (found by fuzz_pcd). Throws InputError with
/// the line of the problem.
/// Every line of an ASCII PCD body must start with a number (or nan/inf): PCL's reader takes a
/// body line that starts with a header word such as COLUMNS for a header entry, drops its field
/// list and then reads out of bounds (a segfault found by fuzz_pcd).
void checkPcdAsciiBody(const std::string& path, std::istream& in, std::size_t number) {
  std::string line;
  while (std::getline(in, line)) {
    ++number;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    const char c = static_cast<char>(std::tolower(static_cast<unsigned char>(line[first])));
    const bool numeric = std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.' ||
                         line.compare(first, 3, "nan") == 0 || line.compare(first, 3, "NaN") == 0 ||
                         line.compare(first, 3, "inf") == 0 || line.compare(first, 3, "Inf") == 0;
    if (!numeric) throw InputError(path, number, "ASCII data line does not start with a number");
  }
}

/// LZF (PCL's binary_compressed) expands a token of at most 3 bytes to at most 264: a payload
/// can stand for at most this many times its size.
constexpr double kMaxLzfExpansion = 88.0;

/// The two sizes that open a binary_compressed payload (uint32 compressed, uint32 uncompressed,
/// little endian) against the header and the file: PCL allocates the uncompressed size it reads
/// (0xFFFFFFF0 in a 64 KB file asked for 4 GB and then 8 GB, issue #21).
void checkPcdCompressed(const std::string& path, std::ifstream& in, std::streamoff header_end,
                        std::streamoff payload, std::size_t expected_bytes) {
  if (payload < 8) throw InputError(path, 0, "compressed data missing (truncated file?)");
  unsigned char sizes[8];
  in.clear();
  in.seekg(header_end);
  in.read(reinterpret_cast<char*>(sizes), 8);
  if (!in) throw InputError(path, 0, "compressed data missing (truncated file?)");
  auto le32 = [&](int o) {
    return static_cast<std::uint32_t>(sizes[o]) | static_cast<std::uint32_t>(sizes[o + 1]) << 8 |
           static_cast<std::uint32_t>(sizes[o + 2]) << 16 | static_cast<std::uint32_t>(sizes[o + 3]) << 24;
  };
  const std::uint32_t compressed = le32(0), uncompressed = le32(4);
  if (static_cast<std::streamoff>(compressed) > payload - 8)
    throw InputError(path, 0,
                     "compressed size " + std::to_string(compressed) +
                         " bytes is more than the file holds (" + std::to_string(payload - 8) + ")");
  if (uncompressed != expected_bytes)
    throw InputError(path, 0,
                     "uncompressed size " + std::to_string(uncompressed) +
                         " bytes differs from POINTS x point size (" + std::to_string(expected_bytes) + ")");
  if (static_cast<double>(uncompressed) > kMaxLzfExpansion * static_cast<double>(compressed) + 16.0)
    throw InputError(path, 0,
                     "uncompressed size " + std::to_string(uncompressed) + " bytes cannot come from " +
                         std::to_string(compressed) + " compressed bytes (LZF expands at most 88x)");
}

/// Checks a PLY header before PCL's reader sees the file: PCL aborts (an assertion, exit 134) on
/// an element count of 2^32 or more and allocates what the header says (issue #21). Every
/// element's count is bounded by what the rest of the file can hold: an ASCII entry takes at
/// least two bytes a property ("0 "), a binary one its scalar properties' sizes (a list at least
/// its count's size).
void checkPlyHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open");
  std::string line;
  std::size_t number = 0;
  bool ascii = true, ended = false;
  struct Element {
    std::string name;
    unsigned long long count = 0;
    std::size_t min_bytes = 0, line = 0;
  };
  std::vector<Element> elements;
  static const std::map<std::string, std::size_t> sizes = {
      {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},  {"short", 2}, {"ushort", 2},
      {"int16", 2}, {"uint16", 2},  {"int", 4},    {"uint", 4},   {"int32", 4}, {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  while (std::getline(in, line)) {
    ++number;
    if (number > 1000)
      throw InputError(path, number, "no end_header in the first 1000 lines (not a PLY file?)");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (number == 1) {
      if (key != "ply") throw InputError(path, 1, "does not start with 'ply'");
      continue;
    }
    if (key == "format") {
      std::string f;
      words >> f;
      if (f != "ascii" && f != "binary_little_endian" && f != "binary_big_endian")
        throw InputError(path, number, "unknown PLY format '" + f.substr(0, 40) + "'");
      ascii = f == "ascii";
    } else if (key == "element") {
      Element e;
      std::string count;
      words >> e.name >> count;
      char* end = nullptr;
      e.count = std::strtoull(count.c_str(), &end, 10);
      if (count.empty() || *end != '\0' || count[0] == '-' || e.count >= (1ull << 31))
        throw InputError(path, number, "bad element count '" + count.substr(0, 40) + "' (at most 2^31 - 1)");
      e.line = number;
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) throw InputError(path, number, "property before any element");
      std::string type;
      words >> type;
      if (type == "list") words >> type;  // the count's type
      const auto size = sizes.find(type);
      if (size == sizes.end())
        throw InputError(path, number, "unknown PLY property type '" + type.substr(0, 40) + "'");
      elements.back().min_bytes += ascii ? 2 : size->second;
    } else if (key == "end_header") {
      ended = true;
      break;
    }
  }
  if (!ended) throw InputError(path, number, "no end_header line (truncated file?)");
  const std::streamoff header_end = in.tellg();
  in.seekg(0, std::ios::end);
  const double payload = static_cast<double>(in.tellg() - header_end);
  double needed = 0;
  for (const Element& e : elements) {
    needed += static_cast<double>(e.count) * static_cast<double>(std::max<std::size_t>(e.min_bytes, 1));
    if (needed > payload + 1)  // + 1: the last ASCII line may lack its newline
      throw InputError(path, e.line,
                       "element " + e.name.substr(0, 40) + " of " + std::to_string(e.count) +
                           " entries needs more bytes than the file holds (truncated file?)");
  }
}

/// VIEWPOINT tx ty tz qw qx qy qz: the sensor pose of the cloud, the rays' origin of a
/// DynamicMap frame. NaN and 1e30 were accepted (issue #21).
void checkViewpoint(const std::string& path, std::size_t number, const std::vector<std::string>& values) {
  if (values.size() != 7) throw InputError(path, number, "VIEWPOINT needs 7 values (tx ty tz qw qx qy qz)");
  double v[7];
  for (int i = 0; i < 7; ++i) {
    char* end = nullptr;
    v[i] = std::strtod(values[static_cast<std::size_t>(i)].c_str(), &end);
    if (end == values[static_cast<std::size_t>(i)].c_str() || *end != '\0' || !std::isfinite(v[i]))
      throw InputError(path, number,
                       "VIEWPOINT value '" + values[static_cast<std::size_t>(i)].substr(0, 24) +
                           "' is not a finite number");
  }
  for (int i = 0; i < 3; ++i)
    if (std::abs(v[i]) > 1e6)
      throw InputError(path, number,
                       "VIEWPOINT position " + values[static_cast<std::size_t>(i)].substr(0, 24) +
                           " m is out of range (at most 1e6 m)");
  const double norm = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
  if (std::abs(norm - 1.0) > 1e-2)
    throw InputError(path, number,
                     "VIEWPOINT quaternion is not unit length (norm " + std::to_string(norm) + ")");
}

void checkPcdHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open");
  std::map<std::string, std::vector<std::string>> entries;
  std::string line, data;
  std::size_t number = 0;
  std::streamoff header_end = 0;
  std::ptrdiff_t last_rank = 0;
  while (std::getline(in, line)) {
    ++number;
    if (number > 64)
      throw InputError(path, number, "no DATA line in the first 64 header lines (not a PCD file?)");
    std::istringstream words(line);
    std::string key;
    // PCL skips an empty line but takes a line of only blanks ("\r" in a CRLF file) for the end
    // of the header and then reads a cloud without fields (a null dereference found by fuzz_pcd)
    if (line.empty()) continue;
    if (!(words >> key))
      throw InputError(path, number, "blank header line that is not empty (only spaces, tabs or CR)");
    if (key[0] == '#') continue;
    std::vector<std::string> values;
    for (std::string v; words >> v;) values.push_back(v);
    static const char* known[] = {"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                  "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    if (std::find(std::begin(known), std::end(known), key) == std::end(known))
      throw InputError(path, number, "unknown PCD header entry '" + key.substr(0, 40) + "'");
    if (values.empty()) throw InputError(path, number, key + " without a value");
    // PCL's reader applies the entries in file order and trusts FIELDS, SIZE, TYPE and COUNT to
    // agree; a repeated entry or COUNT 0 (which it drops, field and all) makes it index past
    // its own field list (std::out_of_range, found by fuzz_pcd).
    if (!entries.emplace(key, values).second)
      throw InputError(path, number, "PCD header entry " + key + " appears twice");
    // the PCD specification's order (VERSION, COUNT and VIEWPOINT may be left out)
    const auto rank = std::find(std::begin(known), std::end(known), key) - std::begin(known);
    if (rank < last_rank)
      throw InputError(
          path, number,
          key + " after " + known[last_rank] +
              " (the PCD header order is VERSION FIELDS SIZE TYPE COUNT WIDTH HEIGHT VIEWPOINT POINTS DATA)");
    last_rank = rank;
    if (key == "VIEWPOINT") checkViewpoint(path, number, values);
    if (key == "DATA") {
      data = values[0];
      header_end = in.tellg();
      break;
    }
  }
  if (data.empty()) throw InputError(path, number, "no DATA line (not a PCD file?)");
  for (const char* key : {"FIELDS", "SIZE", "TYPE", "WIDTH", "HEIGHT", "POINTS"})
    if (!entries.count(key))
      throw InputError(path, number, std::string("PCD header has no ") + key + " line");
  const std::size_t fields = entries["FIELDS"].size();
  if (entries["SIZE"].size() != fields || entries["TYPE"].size() != fields ||
      (entries.count("COUNT") && entries["COUNT"].size() != fields))
    throw InputError(path, number, "FIELDS, SIZE, TYPE and COUNT name different numbers of fields");
  auto count = [&](const std::string& text, const char* what) {
    char* end = nullptr;
    const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
    if (end == text.c_str() || *end != '\0' || text[0] == '-' || v > (1ull << 32))
      throw InputError(path, number, std::string("bad ") + what + " '" + text.substr(0, 40) + "'");
    return static_cast<std::size_t>(v);
  };
  std::size_t point_bytes = 0;
  for (std::size_t f = 0; f < fields; ++f) {
    const std::size_t size = count(entries["SIZE"][f], "SIZE");
    if (size != 1 && size != 2 && size != 4 && size != 8)
      throw InputError(path, number, "SIZE must be 1, 2, 4 or 8");
    const std::string& type = entries["TYPE"][f];
    if (type != "F" && type != "I" && type != "U") throw InputError(path, number, "TYPE must be F, I or U");
    const std::size_t elements = entries.count("COUNT") ? count(entries["COUNT"][f], "COUNT") : 1;
    if (elements == 0) throw InputError(path, number, "COUNT must be at least 1");
    point_bytes += size * elements;
  }
  const std::size_t points = count(entries["POINTS"][0], "POINTS");
  if (count(entries["WIDTH"][0], "WIDTH") * count(entries["HEIGHT"][0], "HEIGHT") != points)
    throw InputError(path, number, "WIDTH x HEIGHT differs from POINTS");
  if (data != "ascii" && data != "binary" && data != "binary_compressed")
    throw InputError(path, number, "DATA must be ascii, binary or binary_compressed");
  if (data == "ascii") checkPcdAsciiBody(path, in, number);
  in.clear();
  in.seekg(0, std::ios::end);
  const std::streamoff payload = in.tellg() - header_end;
  if (data == "binary" &&
      static_cast<double>(payload) < static_cast<double>(points) * static_cast<double>(point_bytes))
    throw InputError(path, number, "binary data shorter than POINTS x point size (truncated file?)");
  if (data == "binary_compressed" && points > 0)
    checkPcdCompressed(path, in, header_end, payload, points * point_bytes);
}

/// PCD and PLY: read through PCL's own readers into a blob, then into BeamPoint.
Cloud loadWithPcl(const std::string& path, Format format, bool* has_intensity) {
  std::error_code ec;
  if (std::filesystem::file_size(path, ec) == 0 && !ec) throw InputError(path, 0, "empty file");
  if (format == Format::Pcd) checkPcdHeader(path);
  if (format == Format::Ply) checkPlyHeader(path);
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  int version = 0;
  int status = -1;
  try {
    status = format == Format::Pcd ? pcl::PCDReader().read(path, blob, origin, orientation, version)
                                   : pcl::PLYReader().read(path, blob, origin, orientation, version);
  } catch (const std::exception& e) {
    // PCL's readers throw on some malformed input (pcl::IOException, std::out_of_range); the
    // header checks above catch the known cases, this keeps any other one an input error.
    throw InputError(path, 0,
                     std::string("not a readable ") + formatName(format) +
                         " file (PCL's reader failed: " + e.what() + ")");
  }
  if (status < 0)
    throw InputError(path, 0, "not a readable " + formatName(format) + " file (PCL's reader rejected it)");
  if (!hasField(blob, "x") || !hasField(blob, "y") || !hasField(blob, "z"))
    throw InputError(path, 0, "cloud has no x, y, z fields");
  if (has_intensity) *has_intensity = hasField(blob, "intensity");
  Cloud cloud = hasField(blob, "intensity") ? fromBlob<pcl::PointXYZI>(blob) : fromBlob<pcl::PointXYZ>(blob);
  cloud.sensor_origin_ = origin;
  cloud.sensor_orientation_ = orientation;
  finishCloud(cloud);
  // NaN policy: PCL marks no-return pixels of organised clouds with NaN; they are not points.
  // The survivors keep their index in the file as `beam`.
  Cloud finite;
  finite.sensor_origin_ = cloud.sensor_origin_;
  finite.sensor_orientation_ = cloud.sensor_orientation_;
  finite.reserve(cloud.size());
  for (const auto& p : cloud)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) finite.push_back(p);
  return finite;
}

std::vector<std::string_view> splitCsv(std::string_view line, std::vector<std::string_view>& fields) {
  if (line.find(',') == std::string_view::npos) {
    splitFields(line, fields);
    return fields;
  }
  fields.clear();
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    std::string_view f =
        line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    while (!f.empty() && (f.front() == ' ' || f.front() == '\t')) f.remove_prefix(1);
    while (!f.empty() && (f.back() == ' ' || f.back() == '\t' || f.back() == '\r')) f.remove_suffix(1);
    fields.push_back(f);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

bool isHeader(const std::vector<std::string_view>& fields) {
  for (auto f : fields) {
    if (f.empty()) continue;
    const char c = f[0];
    if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.')) return true;
  }
  return false;
}

}  // namespace

Cloud loadCsvCloud(const std::string& path, bool* has_intensity) {
  LineSource source(path);
  std::vector<std::string_view> fields;
  std::size_t columns = 0, ix = 0, iy = 1, iz = 2;
  std::ptrdiff_t ii = -1;
  Cloud cloud;
  std::string_view line;
  bool first = true;
  while (source.next(line)) {
    splitCsv(line, fields);
    if (fields.empty() || (fields.size() == 1 && fields[0].empty())) continue;
    if (first) {
      first = false;
      columns = fields.size();
      if (columns < 3)
        throw InputError(
            path, source.lineNumber(),
            "CSV row has " + std::to_string(columns) + " columns, expected at least 3 (x, y, z)");
      if (isHeader(fields)) {
        auto find = [&](const char* name) -> std::ptrdiff_t {
          for (std::size_t i = 0; i < fields.size(); ++i)
            if (fields[i] == name) return static_cast<std::ptrdiff_t>(i);
          return -1;
        };
        const auto fx = find("x"), fy = find("y"), fz = find("z");
        if (fx < 0 || fy < 0 || fz < 0)
          throw InputError(path, source.lineNumber(), "CSV header has no x, y and z columns");
        ix = static_cast<std::size_t>(fx);
        iy = static_cast<std::size_t>(fy);
        iz = static_cast<std::size_t>(fz);
        ii = find("intensity");
        continue;
      }
    }
    if (fields.size() != columns)
      throw InputError(
          path, source.lineNumber(),
          "CSV row has " + std::to_string(fields.size()) + " columns, expected " + std::to_string(columns));
    BeamPoint p;
    p.x = static_cast<float>(parseNumber(fields[ix], source, "x"));
    p.y = static_cast<float>(parseNumber(fields[iy], source, "y"));
    p.z = static_cast<float>(parseNumber(fields[iz], source, "z"));
    p.intensity =
        ii >= 0 ? static_cast<float>(parseNumber(fields[static_cast<std::size_t>(ii)], source, "intensity"))
                : 0.0f;
    cloud.push_back(p);
  }
  if (source.lineNumber() == 0) throw InputError(path, 0, "empty file");
  finishCloud(cloud);
  if (has_intensity) *has_intensity = ii >= 0;
  return cloud;
}

Cloud loadKittiCloud(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open: " + std::string(std::strerror(errno)));
  const auto bytes = static_cast<std::size_t>(fs::file_size(path));
  if (bytes == 0) throw InputError(path, 0, "empty file");
  if (bytes % 16 != 0)
    throw InputError(
        path, 0,
        "size " + std::to_string(bytes) + " bytes is not a multiple of 16 (x, y, z, reflectance float32)");
  std::vector<float> raw(bytes / 4);
  in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(bytes));
  if (!in) throw InputError(path, 0, "read failed (truncated file?)");
  Cloud cloud;
  cloud.resize(bytes / 16);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    cloud[i].x = raw[4 * i];
    cloud[i].y = raw[4 * i + 1];
    cloud[i].z = raw[4 * i + 2];
    cloud[i].intensity = raw[4 * i + 3];
  }
  requireFinite(cloud, path);
  finishCloud(cloud);
  return cloud;
}

std::vector<std::uint32_t> loadKittiLabels(const std::string& path, std::size_t expected_points) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open: " + std::string(std::strerror(errno)));
  const auto bytes = static_cast<std::size_t>(fs::file_size(path));
  if (bytes % 4 != 0)
    throw InputError(path, 0,
                     "size " + std::to_string(bytes) + " bytes is not a multiple of 4 (uint32 labels)");
  if (expected_points != 0 && bytes / 4 != expected_points)
    throw InputError(
        path, 0, std::to_string(bytes / 4) + " labels for " + std::to_string(expected_points) + " points");
  std::vector<std::uint32_t> labels(bytes / 4);
  in.read(reinterpret_cast<char*>(labels.data()), static_cast<std::streamsize>(bytes));
  if (!in) throw InputError(path, 0, "read failed (truncated file?)");
  return labels;
}

Cloud loadCloud(const std::string& path, Format format, bool* has_intensity) {
  if (format == Format::Auto) format = detectFormat(path);
  Cloud cloud;
  switch (format) {
    case Format::Pcd:
    case Format::Ply:
      cloud = loadWithPcl(path, format, has_intensity);
      break;  // drops NaN points
    case Format::Csv:
      cloud = loadCsvCloud(path, has_intensity);
      break;
    case Format::Kitti:
      cloud = loadKittiCloud(path);
      if (has_intensity) *has_intensity = true;  // the reflectance column
      break;
    default:
      throw InputError(path, 0, "format '" + formatName(format) + "' is not a single cloud");
  }
  requireFinite(cloud, path);
  return cloud;
}

std::vector<std::string> listSequenceFrames(const std::string& folder, const std::string& sub,
                                            const std::vector<std::string>& extensions) {
  std::vector<std::string> frames;
  const fs::path dir = fs::path(folder) / sub;
  const std::string where = sub.empty() ? std::string("the folder") : sub + "/";
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.is_regular_file() &&
        std::count(extensions.begin(), extensions.end(), entry.path().extension().string()))
      frames.push_back(entry.path().string());
  if (ec) throw InputError(folder, 0, "cannot list " + where + ": " + ec.message());
  std::string names;
  for (const auto& e : extensions) names += (names.empty() ? "" : " / ") + e;
  if (frames.empty()) throw InputError(folder, 0, where + " holds no " + names + " files");
  std::sort(frames.begin(), frames.end());
  return frames;
}

void savePcdAtomic(const std::string& path, const Cloud& cloud) {
  AtomicFile file(path);
  int status = -1;
  try {
    status = pcl::PCDWriter().writeBinary(file.temporaryPath(), cloud);
  } catch (const std::exception& e) {
    // PCL throws when the disk is full ("Error during raw_fallocate"), which was exit 1 (#21)
    throw OutputError(path, std::string("cannot write PCD (disk full?): ") + e.what());
  }
  if (status != 0) throw OutputError(path, "cannot write PCD (disk full?)");
  file.commit();
}

namespace {
Eigen::Isometry3f viewpoint(const Cloud& cloud) {
  return Eigen::Translation3f(cloud.sensor_origin_.head<3>()) * cloud.sensor_orientation_.normalized();
}
}  // namespace

Cloud inWorldFrame(const Cloud& sensor_frame) {
  Cloud world = sensor_frame;
  const Eigen::Isometry3f pose = viewpoint(world);
  for (auto& p : world.points) p.getVector3fMap() = pose * p.getVector3fMap();
  return world;
}

void intoSensorFrame(Cloud& world_frame) {
  const Eigen::Isometry3f inverse = viewpoint(world_frame).inverse();
  for (auto& p : world_frame.points) p.getVector3fMap() = inverse * p.getVector3fMap();
}

Eigen::Isometry3d sensorPose(const Cloud& cloud) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = cloud.sensor_origin_.head<3>().cast<double>();
  T.linear() = cloud.sensor_orientation_.cast<double>().normalized().toRotationMatrix();
  return T;
}

}  // namespace landscape
