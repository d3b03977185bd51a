// libFuzzer target for one reader, chosen at compile time by LANDSCAPE_FUZZ_TARGET:
//   cmu carmen carmen-gz dpslam bag pcd ply csv kitti map
// (carmen-gz: the input is a gzip stream the CARMEN reader decompresses; bag: a ROS 1 bag)
// The input goes to a temporary file (the readers read files) and through the reader; an
// InputError is the expected answer to bad input, anything else (a crash, a sanitizer report, an
// uncaught exception) is a finding. Built by `make fuzz` with clang (-fsanitize=fuzzer,address,undefined).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>

#include "landscape/core/error.h"
#include "landscape/io/cloud_io.h"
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

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using landscape::Format;
  const std::string target = LANDSCAPE_FUZZ_TARGET;
  try {
    if (target == "map") {
      // the input is a YAML, a NUL byte, then the PGM it names as "f.pgm"
      std::size_t split = 0;
      while (split < size && data[split] != 0) ++split;
      writeFile(scratch() + "/f.yaml", data, split);
      writeFile(scratch() + "/f.pgm", data + std::min(size, split + 1), size - std::min(size, split + 1));
      landscape::readMapServer(scratch() + "/f.yaml");
      return 0;
    }
    const std::string ext = target == "kitti" ? ".bin" : target == "carmen-gz" ? ".log.gz" : "." + target;
    const std::string path = scratch() + "/input" + ext;
    writeFile(path, data, size);
    if (target == "cmu")
      readLog(path, Format::Cmu);
    else if (target == "carmen" || target == "carmen-gz")
      readLog(path, Format::Carmen);
    else if (target == "bag")
      readLog(path, Format::RosBag);
    else if (target == "dpslam")
      readLog(path, Format::Dpslam);
    else if (target == "pcd")
      landscape::loadCloud(path, Format::Pcd);
    else if (target == "ply")
      landscape::loadCloud(path, Format::Ply);
    else if (target == "csv")
      landscape::loadCloud(path, Format::Csv);
    else if (target == "kitti")
      landscape::loadCloud(path, Format::Kitti);
  } catch (const landscape::InputError&) {
    // the one expected answer to bad input
  }
  return 0;
}
