#include "landscape/error.h"

namespace landscape {
namespace {
std::string formatMessage(const std::string& file, std::size_t line, const std::string& problem) {
  if (line == 0) return file + ": " + problem;
  return file + ":" + std::to_string(line) + ": " + problem;
}
}  // namespace

InputError::InputError(std::string file, std::size_t line, const std::string& problem)
    : std::runtime_error(formatMessage(file, line, problem)),
      file_(std::move(file)),
      line_(line),
      problem_(problem) {}

OutputError::OutputError(const std::string& path, const std::string& problem)
    : std::runtime_error(path + ": " + problem) {}

}  // namespace landscape
