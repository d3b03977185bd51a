#include "core/spool.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "landscape/core/error.h"

namespace landscape {

CodeSpool::CodeSpool(const std::string& folder) : folder_(folder) {
  std::string name = (folder.empty() ? std::string(".") : folder) + "/.landscape-spool-XXXXXX";
  const int fd = ::mkstemp(name.data());
  if (fd < 0) throw OutputError(folder, std::string("cannot make a temporary file: ") + std::strerror(errno));
  ::unlink(name.c_str());
  file_ = ::fdopen(fd, "w+b");
  if (!file_) {
    ::close(fd);
    throw OutputError(folder, "cannot open a temporary file");
  }
}

CodeSpool::~CodeSpool() {
  if (file_) std::fclose(file_);
}

void CodeSpool::write(const std::vector<std::uint8_t>& codes) {
  const std::uint64_t n = codes.size();
  packed_.assign((codes.size() + 3) / 4, 0);
  for (std::size_t i = 0; i < codes.size(); ++i)
    packed_[i / 4] |= static_cast<std::uint8_t>((codes[i] & 3u) << (2 * (i % 4)));
  if (std::fwrite(&n, sizeof n, 1, file_) != 1 ||
      (!packed_.empty() && std::fwrite(packed_.data(), 1, packed_.size(), file_) != packed_.size()))
    throw OutputError(folder_, "cannot write a temporary file (disk full?)");
  ++records_;
}

void CodeSpool::rewind() {
  if (std::fflush(file_) != 0 || std::fseek(file_, 0, SEEK_SET) != 0)
    throw OutputError(folder_, "cannot write a temporary file (disk full?)");
}

bool CodeSpool::read(std::vector<std::uint8_t>& codes) {
  std::uint64_t n = 0;
  if (std::fread(&n, sizeof n, 1, file_) != 1) {
    if (std::feof(file_)) return false;
    throw OutputError(folder_, "cannot read back a temporary file");
  }
  packed_.resize(static_cast<std::size_t>((n + 3) / 4));
  if (!packed_.empty() && std::fread(packed_.data(), 1, packed_.size(), file_) != packed_.size())
    throw OutputError(folder_, "a temporary file was cut short");
  codes.resize(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < codes.size(); ++i) codes[i] = (packed_[i / 4] >> (2 * (i % 4))) & 3u;
  return true;
}

}  // namespace landscape
