#include "core/atomic_output.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>

#include "landscape/core/error.h"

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
  if (!fs::is_directory(dir, ec))
    throw OutputError(what, "output folder '" + dir.string() + "' does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw OutputError(what, "output folder '" + dir.string() + "' is not writable: " + std::strerror(errno));
}
/// Whether the process that a staging name (".partial-PID-N", ".NAME.tmp-PID-N") carries after
/// `marker` has died: after a SIGKILL its leftovers stayed forever (issue #21).
bool ownerIsGone(const std::string& name, const std::string& marker) {
  const auto at = name.rfind(marker);
  if (at == std::string::npos) return false;
  const std::string rest = name.substr(at + marker.size());
  char* end = nullptr;
  const long pid = std::strtol(rest.c_str(), &end, 10);
  if (end == rest.c_str() || *end != '-' || pid <= 0) return false;
  return ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

/// Removes the staging folders and temporary files of dead processes from `folder`, once per
/// folder and process.
void removeDeadStaging(const fs::path& folder) {
  static std::mutex mutex;
  static std::set<std::string> swept;
  std::lock_guard<std::mutex> lock(mutex);
  const fs::path dir = folder.empty() ? fs::path(".") : folder;
  if (!swept.insert(fs::absolute(dir).lexically_normal().string()).second) return;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    std::error_code rm;
    if (name.rfind(".partial-", 0) == 0 && ownerIsGone(name, ".partial-"))
      fs::remove_all(it->path(), rm);
    else if (name.size() > 1 && name[0] == '.' && ownerIsGone(name, ".tmp-"))
      fs::remove(it->path(), rm);
  }
}

constexpr const char* kManifest = ".landscape-outputs";  // what the last committed run wrote

std::vector<std::string> readManifest(const fs::path& folder) {
  std::ifstream in(folder / kManifest);
  std::vector<std::string> names;
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line.find('/') == std::string::npos && line != "." && line != "..")
      names.push_back(line);
  return names;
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
  // a bare file name is in the working folder (create_directories("") is an error)
  const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  // a missing folder is made (and removed again if the file is never committed)
  for (fs::path dir = target.parent_path(); !dir.empty() && !fs::exists(dir, ec); dir = dir.parent_path())
    created_.push_back(dir.string());
  fs::create_directories(folder, ec);
  if (ec) throw OutputError(path_, "cannot create the output folder: " + ec.message());
  requireWritableFolder(folder, path_);
  removeDeadStaging(folder);
  temporary_ = (folder / ("." + target.filename().string() + ".tmp-" + uniqueSuffix())).string();
}

AtomicFile::~AtomicFile() {
  if (committed_ || device_) return;
  std::remove(temporary_.c_str());
  std::error_code ec;
  for (const auto& dir : created_) fs::remove(dir, ec);  // only while empty
}

void AtomicFile::commit() {
  if (device_) {
    committed_ = true;
    return;
  }
  if (std::rename(temporary_.c_str(), path_.c_str()) != 0)
    throw OutputError(path_,
                      std::string("cannot rename the finished file into place: ") + std::strerror(errno));
  committed_ = true;
}

void writeTextTo(const std::string& path, const std::string& shown_as, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw OutputError(shown_as, std::string("cannot create: ") + std::strerror(errno));
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.flush();
  if (!out) throw OutputError(shown_as, "write failed (disk full?)");
}

void checkOutputPath(const std::string& path) { const AtomicFile probe(path); }

void writeTextAtomic(const std::string& path, const std::string& text) {
  AtomicFile file(path);
  writeTextTo(file.temporaryPath(), path, text);
  file.commit();
}

StagedFolder::StagedFolder(std::string folder) : folder_(std::move(folder)) {
  std::error_code ec;
  created_ = !fs::exists(folder_, ec);
  fs::create_directories(folder_, ec);
  if (ec) throw OutputError(folder_, "cannot create the output folder: " + ec.message());
  try {
    requireWritableFolder(folder_, folder_);
    // one run at a time writes into a folder: a second one refuses rather than mixing its files
    // with the first's (the lock goes with the process, even on SIGKILL)
    lock_ = ::open(folder_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (lock_ < 0)
      throw OutputError(folder_, std::string("cannot open the output folder: ") + std::strerror(errno));
    if (::flock(lock_, LOCK_EX | LOCK_NB) != 0)
      throw OutputError(folder_, "another landscape run is writing into this folder");
    removeDeadStaging(folder_);
    staging_ = (fs::path(folder_) / (".partial-" + uniqueSuffix())).string();
    fs::create_directory(staging_, ec);
    if (ec) throw OutputError(folder_, "cannot create a staging folder: " + ec.message());
  } catch (...) {
    release();
    throw;
  }
}

void StagedFolder::release() {
  std::error_code ec;
  if (!staging_.empty()) fs::remove_all(staging_, ec);
  // a run that ends without its products leaves no empty folder it created behind
  if (!committed_ && created_) fs::remove(folder_, ec);  // only if empty
  if (lock_ >= 0) ::close(lock_);
  lock_ = -1;
}

StagedFolder::~StagedFolder() { release(); }

std::string StagedFolder::stagedPath(const std::string& name) {
  if (std::find(names_.begin(), names_.end(), name) == names_.end()) names_.push_back(name);
  const fs::path staged = fs::path(staging_) / name;
  if (staged.parent_path() != fs::path(staging_)) {  // a name in a subfolder (pcd/NNNNNN.pcd)
    std::error_code ec;
    fs::create_directories(staged.parent_path(), ec);
    if (ec) throw OutputError(finalPath(name), "cannot create its folder: " + ec.message());
  }
  return staged.string();
}

std::string StagedFolder::finalPath(const std::string& name) const {
  return (fs::path(folder_) / name).string();
}

void StagedFolder::commit() {
  for (const auto& name : names_) {
    std::error_code ec;
    fs::create_directories(fs::path(finalPath(name)).parent_path(), ec);
    fs::rename(fs::path(staging_) / name, finalPath(name), ec);
    if (ec) throw OutputError(finalPath(name), "cannot move into place: " + ec.message());
  }
  // the folder holds this run's products only: what the last run wrote and this one did not
  // (an old map.ot, scan_N.png, frames beyond this log's) goes; files it did not write stay
  for (const auto& old : readManifest(folder_)) {
    if (std::find(names_.begin(), names_.end(), old) != names_.end()) continue;
    std::error_code ec;
    if (fs::is_regular_file(fs::symlink_status(finalPath(old), ec))) fs::remove(finalPath(old), ec);
  }
  std::ostringstream manifest;
  for (const auto& name : names_) manifest << name << "\n";
  writeTextAtomic(finalPath(kManifest), manifest.str());
  committed_ = true;
}

}  // namespace landscape
