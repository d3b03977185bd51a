#include "test_support.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace landscape::test {
namespace fs = std::filesystem;

std::string sharedData(const std::string& relative) {
  const char* env = std::getenv("LANDSCAPE_SHARED_DATA");
  const fs::path root = env ? fs::path(env) : fs::path(LANDSCAPE_SHARED_DATA);
  const fs::path p = root / relative;
  if (!fs::exists(p)) {
    ADD_FAILURE() << "real data missing: " << p << " (set LANDSCAPE_SHARED_DATA to the shared data folder)";
    throw std::runtime_error("real data missing: " + p.string());
  }
  return p.string();
}

std::string sourcePath(const std::string& relative) {
  return (fs::path(LANDSCAPE_SOURCE_DIR) / relative).string();
}

TempDir::TempDir() {
  std::string tmpl = (fs::temp_directory_path() / "landscape-test-XXXXXX").string();
  if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  path_ = tmpl;
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

std::string TempDir::write(const std::string& name, const std::string& content) const {
  const std::string p = file(name);
  std::ofstream(p, std::ios::binary) << content;
  return p;
}

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}
}  // namespace

CliResult runCli(const std::string& args) {
  TempDir capture;
  const std::string out = capture.file("out"), err = capture.file("err");
  const std::string command = std::string(LANDSCAPE_CLI) + " " + args + " >" + out + " 2>" + err;
  const int status = std::system(command.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

std::size_t countEntries(const std::string& folder) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(folder)) ++n;
  return n;
}

}  // namespace landscape::test
