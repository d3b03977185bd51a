#pragma once
/// \file log_classify.h  Every beam of a laser log labelled static, dynamic or invalid (the
/// landscape theory of aggregation), streamed: memory is one window of scans.

#include <array>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "landscape/classifier/scan_classifier.h"
#include "landscape/io/log_reader.h"

namespace landscape {

struct LogClassifyParams {
  Format format = Format::Auto;
  BagTopics topics;
  std::size_t window = kDefaultWindow;  ///< scans in each window
  bool online = false;                  ///< earlier scans only
  ClassifierParams classifier;
  /// scan_N.png pictures into this folder (none when empty): the scans in png_scans, or the
  /// png_count scans with the most dynamic beams (at least 10 scans apart).
  std::string png_folder;
  std::vector<std::size_t> png_scans;
  std::size_t png_count = 6;
  std::string json;  ///< the run summary into this file (none when empty)
};

struct LogClassifyResult {
  std::size_t scans = 0, valid_beams = 0, dynamic_beams = 0;
  std::size_t abstained_windows = 0, abstained_beams = 0;
  std::vector<std::size_t> unreliable_scans;
  std::map<std::string, std::size_t> dynamic_by_evidence;
  double mean_ms = 0.0, median_ms = 0.0, max_ms = 0.0;  ///< per scan
  std::string summary_json;
};

/// \brief `landscape classify LOG`: writes the labels CSV (scan,beam,label), the pictures and the
/// JSON summary when asked, each all or nothing.
class LogClassifyPipeline {
 public:
  explicit LogClassifyPipeline(LogClassifyParams params) : params_(std::move(params)) {}
  /// \throws InputError, OutputError, std::invalid_argument (window 0).
  LogClassifyResult run(const std::string& input, const std::string& labels_csv);

 private:
  LogClassifyParams params_;
};

}  // namespace landscape
