#include "landscape/frame_reader.h"

#include "landscape/scan_cloud.h"

namespace landscape {

FrameReader::FrameReader(const std::string& path, Format format)
    : path_(path), format_(format == Format::Auto ? detectFormat(path) : format) {
  if (isLaserLog(format_)) {
    log_ = openLog(path, format_);
  } else if (format_ == Format::DynamicMap) {
    files_ = listDynamicMapFrames(path);
  } else {
    files_ = {path};
  }
}

FrameReader::~FrameReader() = default;

bool FrameReader::next(Frame& frame) {
  if (log_) {
    if (!log_->next(scan_)) return false;
    frame.index = scan_.index;
    frame.timestamp = scan_.timestamp;
    frame.beams = scan_.size();
    scanToCloud(scan_, frame.cloud);
    return true;
  }
  if (next_file_ == files_.size()) return false;
  const Format file_format = format_ == Format::DynamicMap ? Format::Pcd : format_;
  frame.cloud = loadCloud(files_[next_file_], file_format);
  frame.index = next_file_;
  frame.timestamp = static_cast<double>(next_file_);
  frame.beams = frame.cloud.size();
  frame.cloud.header.seq = static_cast<std::uint32_t>(next_file_);
  ++next_file_;
  return true;
}

}  // namespace landscape
