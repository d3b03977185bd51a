#include "landscape/atomic_output.h"

#include <algorithm>

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "landscape/error.h"

namespace landscape {
namespace fs = std::filesystem;

namespace {
std::string uniqueSuffix() {
  static int counter = 0;
  return std::to_string(::getpid()) + "-" + std::to_string(counter++);
}

void requireWritableFolder(const fs::path& folder, const std::string& what) {
  const fs::path dir = folder.empty() ? fs::path(".") : folder;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw OutputError(what, "output folder '" + dir.string() + "' does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw OutputError(what, "output folder '" + dir.string() + "' is not writable: " + std::strerror(errno));
}
}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  std::error_code ec;
  const auto status = fs::status(path_, ec);
  if (!ec && fs::exists(status) && !fs::is_regular_file(status) && !fs::is_directory(status)) {
    // A device or pipe (/dev/stdout, /dev/full): written straight into, never renamed over
    // (as root a rename would replace the device with a regular file) and never removed.
    device_ = true;
    temporary_ = path_;
    return;
  }
  const fs::path target(path_);
  requireWritableFolder(target.parent_path(), path_);
  temporary_ = (target.parent_path() / ("." + target.filename().string() + ".tmp-" + uniqueSuffix())).string();
}

AtomicFile::~AtomicFile() {
  if (!committed_ && !device_) std::remove(temporary_.c_str());
}

void AtomicFile::commit() {
  if (device_) {
    committed_ = true;
    return;
  }
  if (std::rename(temporary_.c_str(), path_.c_str()) != 0)
    throw OutputError(path_, std::string("cannot rename the finished file into place: ") + std::strerror(errno));
  committed_ = true;
}

namespace {
void writeText(const std::string& path, const std::string& shown_as, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw OutputError(shown_as, std::string("cannot create: ") + std::strerror(errno));
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.flush();
  if (!out) throw OutputError(shown_as, "write failed (disk full?)");
}
}  // namespace

void writeTextAtomic(const std::string& path, const std::string& text) {
  AtomicFile file(path);
  writeText(file.temporaryPath(), path, text);
  file.commit();
}

StagedFolder::StagedFolder(std::string folder) : folder_(std::move(folder)) {
  std::error_code ec;
  fs::create_directories(folder_, ec);
  if (ec) throw OutputError(folder_, "cannot create the output folder: " + ec.message());
  requireWritableFolder(folder_, folder_);
  staging_ = (fs::path(folder_) / (".partial-" + uniqueSuffix())).string();
  fs::create_directory(staging_, ec);
  if (ec) throw OutputError(folder_, "cannot create a staging folder: " + ec.message());
}

StagedFolder::~StagedFolder() {
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

std::string StagedFolder::stagedPath(const std::string& name) {
  if (std::find(names_.begin(), names_.end(), name) == names_.end()) names_.push_back(name);
  return (fs::path(staging_) / name).string();
}

std::string StagedFolder::finalPath(const std::string& name) const { return (fs::path(folder_) / name).string(); }

void StagedFolder::commit() {
  for (const auto& name : names_) {
    std::error_code ec;
    fs::rename(fs::path(staging_) / name, finalPath(name), ec);
    if (ec) throw OutputError(finalPath(name), "cannot move into place: " + ec.message());
  }
}

}  // namespace landscape
