#pragma once
/// \file line_source.h  Streams the lines of a plain or gzip-compressed text file.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace landscape {

/// \brief Reads a text file line by line through zlib, so `.gz` files are read transparently.
/// Memory stays bounded by the read buffer and the longest line.
class LineSource {
 public:
  /// Longest line accepted; a longer one is an InputError (over-long line).
  static constexpr std::size_t kMaxLineBytes = 1 << 20;

  /// \throws InputError when the file cannot be opened.
  explicit LineSource(const std::string& path);
  ~LineSource();
  LineSource(const LineSource&) = delete;
  LineSource& operator=(const LineSource&) = delete;

  /// Next line without its end-of-line characters; false at the end of the file.
  /// \throws InputError on a corrupt compressed stream, a NUL byte or an over-long line.
  bool next(std::string_view& line);

  /// 1-based number of the line last returned by next().
  std::size_t lineNumber() const { return line_number_; }
  const std::string& path() const { return path_; }
  /// Bytes of (decompressed) text consumed so far.
  std::size_t bytesRead() const { return bytes_read_; }

 private:
  bool refill();

  std::string path_;
  void* gz_ = nullptr;  // gzFile, kept opaque so that zlib.h stays out of the header
  std::vector<char> buffer_;
  std::size_t begin_ = 0, end_ = 0;
  std::string carry_;  // a line that spans two buffer fills
  bool eof_ = false;
  std::size_t line_number_ = 0;
  std::size_t bytes_read_ = 0;
};

/// Splits `line` at whitespace (spaces, tabs, '\r') into `fields`, reusing its storage.
void splitFields(std::string_view line, std::vector<std::string_view>& fields);

/// Parses a finite floating-point number.
/// \throws InputError naming `field_name` for a non-number, NaN or Inf.
double parseNumber(std::string_view text, const LineSource& source, const char* field_name);

/// Parses a non-negative integer count. \throws InputError otherwise.
std::size_t parseCount(std::string_view text, const LineSource& source, const char* field_name);

}  // namespace landscape
