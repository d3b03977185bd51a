#include "core/line_source.h"

#include <sys/stat.h>
#include <zlib.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>

#include "landscape/core/error.h"

namespace landscape {
namespace {
constexpr std::size_t kBufferBytes = 1 << 18;

std::string quoted(std::string_view s) {
  constexpr std::size_t kShown = 24;
  std::string out = "'" + std::string(s.substr(0, kShown));
  if (s.size() > kShown) out += "...";
  return out + "'";
}
}  // namespace

LineSource::LineSource(const std::string& path) : path_(path), buffer_(kBufferBytes) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw InputError(path, 0, "cannot open: " + std::string(std::strerror(errno)));
  if (S_ISDIR(st.st_mode)) throw InputError(path, 0, "is a folder, not a file");
  gz_ = gzopen(path.c_str(), "rb");
  if (gz_ == nullptr) throw InputError(path, 0, "cannot open: " + std::string(std::strerror(errno)));
  gzbuffer(static_cast<gzFile>(gz_), 1 << 17);
}

LineSource::~LineSource() {
  if (gz_ != nullptr) gzclose(static_cast<gzFile>(gz_));
}

bool LineSource::refill() {
  if (eof_) return false;
  checkInterrupt();  // a reader skipping a gigabyte of lines without a scan ignored SIGINT (#21)
  const int n = gzread(static_cast<gzFile>(gz_), buffer_.data(), static_cast<unsigned>(buffer_.size()));
  if (n < 0) {
    int code = 0;
    const char* msg = gzerror(static_cast<gzFile>(gz_), &code);
    throw InputError(path_, line_number_ + 1, std::string("corrupt compressed data: ") + msg);
  }
  if (n == 0) {
    int code = 0;
    const char* msg = gzerror(static_cast<gzFile>(gz_), &code);
    if (code != Z_OK && code != Z_STREAM_END)
      throw InputError(path_, line_number_ + 1, std::string("corrupt compressed data: ") + msg);
    eof_ = true;
    return false;
  }
  begin_ = 0;
  end_ = static_cast<std::size_t>(n);
  bytes_read_ += end_;
  return true;
}

bool LineSource::next(std::string_view& line) {
  carry_.clear();
  bool have_any = false;
  for (;;) {
    if (begin_ == end_ && !refill()) {
      if (!have_any) return false;
      break;  // last line without a newline
    }
    const char* start = buffer_.data() + begin_;
    const auto* nl = static_cast<const char*>(std::memchr(start, '\n', end_ - begin_));
    const std::size_t len = nl ? static_cast<std::size_t>(nl - start) : end_ - begin_;
    if (carry_.size() + len > kMaxLineBytes)
      throw InputError(
          path_, line_number_ + 1,
          "line longer than " + std::to_string(kMaxLineBytes) + " bytes (binary or corrupt file?)");
    have_any = true;
    if (nl != nullptr && carry_.empty()) {  // fast path: the whole line is in the buffer
      line = std::string_view(start, len);
      begin_ += len + 1;
      break;
    }
    carry_.append(start, len);
    begin_ += len + (nl ? 1 : 0);
    if (nl != nullptr) {
      line = carry_;
      break;
    }
  }
  if (!carry_.empty()) line = carry_;
  ++line_number_;
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (std::memchr(line.data(), '\0', line.size()) != nullptr)
    throw InputError(path_, line_number_, "NUL byte in a text line (binary file?)");
  return true;
}

void splitFields(std::string_view line, std::vector<std::string_view>& fields) {
  fields.clear();
  std::size_t i = 0;
  const std::size_t n = line.size();
  while (i < n) {
    while (i < n && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    if (i == n) break;
    const std::size_t start = i;
    while (i < n && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    fields.emplace_back(line.data() + start, i - start);
  }
}

double parseNumber(std::string_view text, const LineSource& source, const char* field_name) {
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+') ++first;
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(first, last, value);
  if (ec == std::errc::result_out_of_range)
    throw InputError(source.path(), source.lineNumber(),
                     std::string(field_name) + " " + quoted(text) + " is out of range");
  if (ec != std::errc() || ptr != last)
    throw InputError(source.path(), source.lineNumber(),
                     std::string(field_name) + " " + quoted(text) + " is not a number");
  if (!std::isfinite(value))
    throw InputError(source.path(), source.lineNumber(),
                     std::string(field_name) + " " + quoted(text) + " is not finite");
  return value;
}

std::size_t parseCount(std::string_view text, const LineSource& source, const char* field_name) {
  std::size_t value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size())
    throw InputError(source.path(), source.lineNumber(),
                     std::string(field_name) + " " + quoted(text) + " is not a non-negative integer");
  return value;
}

}  // namespace landscape
