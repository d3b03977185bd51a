#include "landscape/core/error.h"

namespace landscape {
namespace {
std::string formatMessage(const std::string& file, std::size_t line, const std::string& problem) {
  if (line == 0) return file + ": " + problem;
  return file + ":" + std::to_string(line) + ": " + problem;
}
/// `path` as the user will find it: a file in a StagedFolder's staging folder is named by its
/// final place (messages named ".partial-PID-N/map.pgm", issue #21).
std::string finalPlace(std::string path) {
  for (std::size_t at; (at = path.find(".partial-")) != std::string::npos;) {
    if (at > 0 && path[at - 1] != '/') break;
    const std::size_t slash = path.find('/', at);
    if (slash == std::string::npos) break;
    path.erase(at, slash - at + 1);
  }
  return path;
}
}  // namespace

InputError::InputError(std::string file, std::size_t line, const std::string& problem)
    : std::runtime_error(formatMessage(file, line, problem)),
      file_(std::move(file)),
      line_(line),
      problem_(problem) {}

OutputError::OutputError(const std::string& path, const std::string& problem)
    : std::runtime_error(finalPlace(path) + ": " + problem) {}

namespace {
void (*g_interrupt_check)() = nullptr;
}

void setInterruptCheck(void (*check)()) { g_interrupt_check = check; }

void checkInterrupt() {
  if (g_interrupt_check != nullptr) g_interrupt_check();
}

}  // namespace landscape
