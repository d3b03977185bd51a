// libFuzzer target for one reader, chosen by the name it runs under, fuzz_<reader> (one binary,
// linked once, and a link of that name for each reader: tests/fuzz/CMakeLists.txt):
//   cmu carmen carmen-gz dpslam bag pcd ply csv kitti map
//   labels tum relations wean kitti-label sequence detect
// (carmen-gz: the input is a gzip stream the CARMEN reader decompresses; bag: a ROS 1 bag;
// sequence: a KITTI sequence folder; detect: a file without extension, opened as its content says)
// The input goes to a temporary file (the readers read files) and through the reader; an
// InputError is the expected answer to bad input, anything else (a crash, a sanitizer report, an
// uncaught exception) is a finding. Built by `make fuzz` with clang (-fsanitize=fuzzer,address,undefined).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "landscape/core/error.h"
#include "landscape/core/format.h"
#include "landscape/core/labels.h"
#include "landscape/core/trajectory.h"
#include "landscape/eval/evaluation.h"
#include "landscape/io/cloud_io.h"
#include "landscape/io/frame_reader.h"
#include "landscape/io/log_reader.h"
#include "landscape/map/occupancy_grid.h"

namespace {

const std::string& scratch() {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/landscape-fuzz-XXXXXX";
    const char* d = ::mkdtemp(tmpl);
    return std::string(d ? d : "/tmp");
  }();
  return dir;
}

void writeFile(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

void readLog(const std::string& path, landscape::Format format) {
  auto reader = landscape::openLog(path, format);
  reader->setWarningHandler([](const std::string&) {});
  landscape::Scan scan;
  while (reader->next(scan)) {
  }
}

/// The input cut at its NUL bytes into `parts` pieces (the last takes the rest; missing ones are empty).
std::vector<std::string> splitAtNul(const std::uint8_t* data, std::size_t size, std::size_t parts) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (std::size_t k = 0; k + 1 < parts; ++k) {
    std::size_t end = start;
    while (end < size && data[end] != 0) ++end;
    out.emplace_back(reinterpret_cast<const char*>(data) + start, end - start);
    start = std::min(size, end + 1);
  }
  out.emplace_back(reinterpret_cast<const char*>(data) + start, size - start);
  return out;
}

void writeText(const std::string& path, const std::string& text) {
  writeFile(path, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

/// A KITTI sequence folder from poses.txt, calib.txt, times.txt and one velodyne frame (twice).
void readSequence(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  const std::vector<std::string> part = splitAtNul(data, size, 4);
  const std::string dir = scratch() + "/sequence";
  fs::remove_all(dir);
  fs::create_directories(dir + "/velodyne");
  writeText(dir + "/poses.txt", part[0]);
  writeText(dir + "/calib.txt", part[1]);
  writeText(dir + "/times.txt", part[2]);
  writeText(dir + "/velodyne/000000.bin", part[3]);
  writeText(dir + "/velodyne/000001.bin", part[3]);
  landscape::FrameReader frames(dir);
  landscape::Frame frame;
  while (frames.next(frame)) {
  }
}

/// Opens a file by what detectFormat says of its content, as every subcommand does.
void readDetected(const std::string& path) {
  const landscape::Format format = landscape::detectFormat(path);
  if (landscape::isLaserLog(format))
    readLog(path, format);
  else
    landscape::loadCloud(path, format);
}

}  // namespace

// The reader this process fuzzes: its name without "fuzz_" (set once, before the first input).
std::string target;

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  const std::string name = *argc > 0 ? std::filesystem::path((*argv)[0]).filename().string() : "";
  static const std::vector<std::string> readers = {
      "cmu", "carmen", "carmen-gz", "dpslam",    "bag",  "pcd",         "ply",      "csv",   "kitti",
      "map", "labels", "tum",       "relations", "wean", "kitti-label", "sequence", "detect"};
  for (const std::string& reader : readers)
    if (name == "fuzz_" + reader) target = reader;
  if (target.empty()) {
    std::fprintf(stderr, "fuzz_reader: run it as fuzz_<reader> (a link), one of cmu carmen ... detect\n");
    std::exit(2);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using landscape::Format;
  try {
    if (target == "sequence") {
      readSequence(data, size);
      return 0;
    }
    if (target == "map") {
      // the input is a YAML, a NUL byte, then the PGM it names as "f.pgm"
      std::size_t split = 0;
      while (split < size && data[split] != 0) ++split;
      writeFile(scratch() + "/f.yaml", data, split);
      writeFile(scratch() + "/f.pgm", data + std::min(size, split + 1), size - std::min(size, split + 1));
      landscape::readMapServer(scratch() + "/f.yaml");
      return 0;
    }
    const std::string ext = target == "kitti"         ? ".bin"
                            : target == "carmen-gz"   ? ".log.gz"
                            : target == "labels"      ? ".csv"
                            : target == "relations"   ? ".relations"
                            : target == "wean"        ? ".dat"
                            : target == "kitti-label" ? ".label"
                            : target == "detect"      ? ""
                                                      : "." + target;
    const std::string path = scratch() + "/input" + ext;
    writeFile(path, data, size);
    if (target == "cmu")
      readLog(path, Format::Cmu);
    else if (target == "carmen" || target == "carmen-gz")
      readLog(path, Format::Carmen);
    else if (target == "bag") {
      // as every subcommand opens one: scans (LaserScan) or clouds (PointCloud2), by its topics
      landscape::FrameReader frames(path, Format::RosBag);
      landscape::Frame frame;
      while (frames.next(frame)) {
      }
    } else if (target == "dpslam")
      readLog(path, Format::Dpslam);
    else if (target == "pcd")
      landscape::loadCloud(path, Format::Pcd);
    else if (target == "ply")
      landscape::loadCloud(path, Format::Ply);
    else if (target == "csv")
      landscape::loadCloud(path, Format::Csv);
    else if (target == "kitti")
      landscape::loadCloud(path, Format::Kitti);
    else if (target == "labels")
      landscape::readLabels(path);
    else if (target == "tum") {
      landscape::readTum(path);
      landscape::readTum3(path);
    } else if (target == "relations")
      landscape::readRelations(path);
    else if (target == "wean")
      landscape::readWeanMap(path);
    else if (target == "kitti-label")
      landscape::loadKittiLabels(path, size / 4);
    else if (target == "detect")
      readDetected(path);
  } catch (const landscape::InputError&) {
    // the one expected answer to bad input
  }
  return 0;
}
