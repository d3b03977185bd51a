#pragma once
// Helpers shared by the tests: the real data folder, temporary folders, running the CLI.

#include <string>

namespace landscape::test {

/// Path of `relative` inside ../shared/data. Fails the test loudly (never skips) when the data
/// folder or the file is missing.
std::string sharedData(const std::string& relative);

/// Path of `relative` inside the project's source tree.
std::string sourcePath(const std::string& relative);

/// A fresh, empty temporary folder, removed when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }
  /// Writes `content` into `name` and returns its path.
  std::string write(const std::string& name, const std::string& content) const;

 private:
  std::string path_;
};

struct CliResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

/// Runs the `landscape` CLI with `args` (shell-quoted by the caller where needed).
CliResult runCli(const std::string& args);

/// Number of entries (files and folders, hidden ones included) in `folder`.
std::size_t countEntries(const std::string& folder);

}  // namespace landscape::test
