#include "landscape/core/progress.h"

#include <unistd.h>

#include <chrono>
#include <iostream>

#include "landscape/core/error.h"

namespace landscape {
namespace {
ProgressOutput g_output = ProgressOutput::Off;

double nowSeconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}
}  // namespace

void setProgressOutput(ProgressOutput output) { g_output = output; }

bool stderrIsTerminal() { return ::isatty(2) != 0; }

Progress::Progress(std::string label, std::size_t total)
    : label_(std::move(label)),
      total_(total),
      enabled_(g_output == ProgressOutput::Stderr),
      live_(enabled_ && stderrIsTerminal()) {}

void Progress::update(std::size_t done) {
  checkInterrupt();
  if (!enabled_) return;
  const double t = nowSeconds();
  if (started_ < 0.0) started_ = t;
  if (live_) {
    // on a terminal: a live line
    if (t - last_ < 0.1) return;
    last_ = t;
    std::cerr << "\r" << label_ << " " << done;
    if (total_ > 0) std::cerr << "/" << total_;
    std::cerr << std::flush;
    return;
  }
  // in a log file: a line every kProgressLogInterval
  if (t - (last_ < 0.0 ? started_ : last_) < kProgressLogInterval) return;
  last_ = t;
  std::cerr << label_ << " " << done;
  if (total_ > 0) std::cerr << "/" << total_;
  std::cerr << " (" << static_cast<long>(t - started_) << " s)\n" << std::flush;
}

void Progress::finish() {
  if (live_ && last_ >= 0.0) std::cerr << "\r\033[K" << std::flush;
}

}  // namespace landscape
