#pragma once
/// \file progress.h  Progress of the library's long loops: silent unless a program turns it on
/// (the `landscape` CLI does, on stderr), and a point where SIGINT handling can stop the loop.

#include <cstddef>
#include <string>

namespace landscape {

/// Seconds between two progress lines when stderr is no terminal.
constexpr double kProgressLogInterval = 10.0;

/// Where Progress draws: nowhere (the library's default), or stderr: a live line on a terminal,
/// else a line every kProgressLogInterval.
enum class ProgressOutput { Off, Stderr };
void setProgressOutput(ProgressOutput output);

/// True when stderr is a terminal (progress lines are drawn live only then).
bool stderrIsTerminal();

/// \brief Progress of a long run ("<label> <done>[/<total>]"); every update() also calls
/// checkInterrupt() (error.h), so an installed SIGINT check stops the loop there.
class Progress {
 public:
  explicit Progress(std::string label, std::size_t total = 0);
  void update(std::size_t done);
  void finish();

 private:
  std::string label_;
  std::size_t total_;
  bool enabled_, live_;
  double last_ = -1.0;
  double started_ = -1.0;
};

}  // namespace landscape
