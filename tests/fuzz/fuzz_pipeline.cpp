// libFuzzer target for the pipeline behind the readers: a short fuzzed laser log (a CARMEN log by
// its seeds, any format detectFormat accepts) run end to end through `classify` and `slam`
// (LogClassifyPipeline and LogSlamPipeline: labels, trajectory, maps, summary). The defaults, but
// for a window of kWindow scans: a full window, and a third of the default's cost an input.
// An InputError is the expected answer to bad input; a crash, a sanitizer report or any other
// exception is a finding, as for the readers (fuzz_reader.cpp). Built by `make fuzz`.
#include <unistd.h>

#include <cstdint>
#include <fstream>
#include <string>

#include "landscape/core/error.h"
#include "landscape/pipeline/log_classify.h"
#include "landscape/pipeline/log_slam.h"

namespace {

const std::string& scratch() {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/landscape-fuzz-XXXXXX";
    const char* d = ::mkdtemp(tmpl);
    return std::string(d ? d : "/tmp");
  }();
  return dir;
}

/// Scans of a classification window: at least min_window (4), so a window is judged, not skipped.
constexpr std::size_t kWindow = 6;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string log = scratch() + "/input.log";
  {
    std::ofstream out(log, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  const auto quiet = [](const std::string&) {};
  try {
    landscape::LogClassifyParams classify;
    classify.window = kWindow;
    landscape::LogClassifyPipeline(classify).run(log, scratch() + "/labels.csv");
  } catch (const landscape::InputError&) {
    return 0;  // the one expected answer to bad input; slam would give the same
  }
  try {
    landscape::LogSlamParams slam;
    slam.window = kWindow;
    slam.warnings = quiet;
    slam.map.png = false;  // the picture's encoder is libpng's, and costs more than the rest
    landscape::LogSlamPipeline(slam).run(log, scratch() + "/slam");
  } catch (const landscape::InputError&) {
  }
  return 0;
}
