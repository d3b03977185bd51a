#pragma once
/// \file error.h  Errors for bad input: one sentence naming the file, the line and the problem.

#include <cstddef>
#include <stdexcept>
#include <string>

namespace landscape {

/// \brief Thrown by every reader on bad input. `what()` is "FILE:LINE: problem"
/// ("FILE: problem" when no line applies). The CLI prints it and exits with code 2.
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::size_t line, const std::string& problem);

  const std::string& file() const { return file_; }
  /// 1-based line number, 0 when the problem is not tied to a line.
  std::size_t line() const { return line_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_;
  std::size_t line_;
  std::string problem_;
};

/// \brief Thrown when an output cannot be written (unwritable folder, full disk).
class OutputError : public std::runtime_error {
 public:
  OutputError(const std::string& path, const std::string& problem);
};

/// \brief Cancellation of long loops inside the library: the readers call checkInterrupt() as
/// they go (every buffer of input, also while they skip lines that hold no scan), which calls
/// the check installed here. A program that handles SIGINT installs a check that throws its own
/// exception; by default there is none.
void setInterruptCheck(void (*check)());
void checkInterrupt();

}  // namespace landscape
