#include "core/spool.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "landscape/core/error.h"

namespace landscape {

Spool::Spool(const std::string& folder) : folder_(folder) {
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

Spool::~Spool() {
  if (file_) std::fclose(file_);
}

void Spool::write(const void* data, std::size_t bytes) {
  const std::uint64_t n = bytes;
  if (std::fwrite(&n, sizeof n, 1, file_) != 1 || (bytes > 0 && std::fwrite(data, 1, bytes, file_) != bytes))
    throw OutputError(folder_, "cannot write a temporary file (disk full?)");
  ++records_;
}

void Spool::rewind() {
  if (std::fflush(file_) != 0 || std::fseek(file_, 0, SEEK_SET) != 0)
    throw OutputError(folder_, "cannot write a temporary file (disk full?)");
}

bool Spool::read(std::vector<std::uint8_t>& record) {
  std::uint64_t n = 0;
  if (std::fread(&n, sizeof n, 1, file_) != 1) {
    if (std::feof(file_)) return false;
    throw OutputError(folder_, "cannot read back a temporary file");
  }
  record.resize(static_cast<std::size_t>(n));
  if (n > 0 && std::fread(record.data(), 1, record.size(), file_) != record.size())
    throw OutputError(folder_, "a temporary file was cut short");
  return true;
}

void CodeSpool::write(const std::vector<std::uint8_t>& codes) {
  // the record: the number of codes (8 bytes), then the codes four to a byte
  const std::uint64_t n = codes.size();
  packed_.assign(sizeof n + (codes.size() + 3) / 4, 0);
  std::memcpy(packed_.data(), &n, sizeof n);
  for (std::size_t i = 0; i < codes.size(); ++i)
    packed_[sizeof n + i / 4] |= static_cast<std::uint8_t>((codes[i] & 3u) << (2 * (i % 4)));
  spool_.write(packed_.data(), packed_.size());
}

void CodeSpool::rewind() { spool_.rewind(); }

bool CodeSpool::read(std::vector<std::uint8_t>& codes) {
  if (!spool_.read(packed_)) return false;
  std::uint64_t n = 0;
  if (packed_.size() < sizeof n) throw OutputError(spool_.folder(), "a temporary file was cut short");
  std::memcpy(&n, packed_.data(), sizeof n);
  if (packed_.size() != sizeof n + (n + 3) / 4)
    throw OutputError(spool_.folder(), "a temporary file was cut short");
  codes.resize(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < codes.size(); ++i) codes[i] = (packed_[sizeof n + i / 4] >> (2 * (i % 4))) & 3u;
  return true;
}

}  // namespace landscape
