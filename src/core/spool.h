#pragma once
/// \file spool.h  Per-point codes written once and read back once, in order, from an unnamed file.

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace landscape {

/// \brief Byte records written once and read back once, in order, from a file created in
/// `folder` and unlinked at once, so nothing stays behind, whatever happens to the process.
class Spool {
 public:
  /// \throws OutputError when no file can be made in `folder`.
  explicit Spool(const std::string& folder);
  ~Spool();
  Spool(const Spool&) = delete;
  Spool& operator=(const Spool&) = delete;

  /// Appends one record of `bytes` bytes. \throws OutputError (a full disk).
  void write(const void* data, std::size_t bytes);
  /// Ends the writing; read() then starts from the first record.
  void rewind();
  /// The next record; false after the last. \throws OutputError when the file is cut short.
  bool read(std::vector<std::uint8_t>& record);
  std::size_t records() const { return records_; }
  const std::string& folder() const { return folder_; }

 private:
  std::string folder_;
  std::FILE* file_ = nullptr;
  std::size_t records_ = 0;
};

/// \brief Records of 2-bit codes (0..3, one per point of a frame) kept on disk (a Spool), four to
/// a byte, instead of in memory: for a pipeline whose second pass needs what its first pass decided
/// about every point, so that its memory follows the mapped area, not the number of frames.
class CodeSpool {
 public:
  /// \throws OutputError when no file can be made in `folder`.
  explicit CodeSpool(const std::string& folder) : spool_(folder) {}

  /// Appends one record (codes above 3 keep their two low bits). \throws OutputError (a full disk).
  void write(const std::vector<std::uint8_t>& codes);
  /// Ends the writing; read() then starts from the first record.
  void rewind();
  /// The next record; false after the last. \throws OutputError when the file is cut short.
  bool read(std::vector<std::uint8_t>& codes);
  std::size_t records() const { return spool_.records(); }

 private:
  Spool spool_;
  std::vector<std::uint8_t> packed_;
};

}  // namespace landscape
