#pragma once
/// \file spool.h  Per-point codes written once and read back once, in order, from an unnamed file.

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace landscape {

/// \brief Records of 2-bit codes (0..3, one per point of a frame) kept on disk, four to a byte,
/// instead of in memory: for a pipeline whose second pass needs what its first pass decided about
/// every point, so that its memory follows the mapped area, not the number of frames. The file is
/// created in `folder` and unlinked at once, so nothing stays behind, whatever happens to the
/// process.
class CodeSpool {
 public:
  /// \throws OutputError when no file can be made in `folder`.
  explicit CodeSpool(const std::string& folder);
  ~CodeSpool();
  CodeSpool(const CodeSpool&) = delete;
  CodeSpool& operator=(const CodeSpool&) = delete;

  /// Appends one record (codes above 3 keep their two low bits). \throws OutputError (a full disk).
  void write(const std::vector<std::uint8_t>& codes);
  /// Ends the writing; read() then starts from the first record.
  void rewind();
  /// The next record; false after the last. \throws OutputError when the file is cut short.
  bool read(std::vector<std::uint8_t>& codes);
  std::size_t records() const { return records_; }

 private:
  std::string folder_;
  std::FILE* file_ = nullptr;
  std::vector<std::uint8_t> packed_;
  std::size_t records_ = 0;
};

}  // namespace landscape
