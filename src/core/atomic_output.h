#pragma once
/// \file atomic_output.h  Outputs that appear whole or not at all.

#include <string>
#include <vector>

namespace landscape {

/// \brief A file written under a temporary name in the same folder and renamed into place by
/// commit(). If commit() is never called (an exception, an interruption) the temporary file is
/// removed, so no half-written output is left behind. A target that is a device or a pipe
/// (/dev/stdout, /dev/full) is written in place.
class AtomicFile {
 public:
  /// \throws OutputError when the target folder does not exist or is not writable.
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::string& temporaryPath() const { return temporary_; }
  const std::string& path() const { return path_; }
  /// Renames the temporary file to path(). \throws OutputError on failure.
  void commit();

 private:
  std::string path_;
  std::string temporary_;
  bool committed_ = false;
  bool device_ = false;               // the target is a device or pipe: written in place
  std::vector<std::string> created_;  // folders made for the file, deepest first (removed on failure)
};

/// \brief Writes `text` to `path` atomically. \throws OutputError (e.g. on a full disk).
void writeTextAtomic(const std::string& path, const std::string& text);
/// Checks, before the work, that `path` can be written (its folder exists or can be made and is
/// writable); nothing stays behind. \throws OutputError.
void checkOutputPath(const std::string& path);
/// Writes `text` to `path` (an AtomicFile's temporary path); errors name `shown_as`. \throws OutputError.
void writeTextTo(const std::string& path, const std::string& shown_as, const std::string& text);

/// \brief A set of output files staged in a hidden folder inside `folder` and moved into it
/// together by commit(); without commit() the staging folder is removed (and `folder` too if
/// this object created it and it is empty). One StagedFolder at a time holds a folder (a lock
/// on it, released with the process); a second one throws OutputError. commit() removes the
/// files the previous commit into the folder wrote (its `.landscape-outputs` list) that this
/// one did not, and never a file the project did not write. Staging left by dead processes is
/// removed.
class StagedFolder {
 public:
  /// Creates `folder` if needed. \throws OutputError when it cannot be created or written.
  explicit StagedFolder(std::string folder);
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;

  /// Where to write the staged file `name` (the same path each time it is asked for).
  std::string stagedPath(const std::string& name);
  /// The final path of `name` after commit().
  std::string finalPath(const std::string& name) const;
  /// Moves every staged file into the folder. \throws OutputError on failure.
  void commit();

 private:
  void release();

  std::string folder_;
  std::string staging_;
  std::vector<std::string> names_;
  bool created_ = false, committed_ = false;
  int lock_ = -1;
};

}  // namespace landscape
