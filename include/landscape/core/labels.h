#pragma once
/// \file labels.h  Per-beam labels: CSV `scan,beam,label` with label static, dynamic or invalid.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace landscape {

enum class Label : std::uint8_t { Static, Dynamic, Invalid };

/// "static", "dynamic", "invalid".
const char* labelName(Label label);

/// \brief One row of a labels file.
struct LabelRow {
  std::uint32_t scan = 0;  ///< 0-based scan index
  std::uint32_t beam = 0;  ///< 0-based beam index
  Label label = Label::Static;
  std::size_t line = 0;  ///< 1-based line it was read from (0 when made in memory)
};

/// \brief Writes the labels CSV (header `scan,beam,label`) atomically. \throws OutputError.
void writeLabels(const std::string& path, const std::vector<LabelRow>& rows);

/// \brief Reads a labels CSV. \throws InputError naming the file and line (bad header, wrong
/// field count, unknown label, duplicate row).
std::vector<LabelRow> readLabels(const std::string& path);

class LineSource;

/// \brief Streams a labels CSV one scan at a time, in the file's order (the format's: scans in
/// input order, each scan's beams 0, 1, ... in a row). Memory is one scan's labels.
class LabelsReader {
 public:
  /// \throws InputError when the file cannot be opened or its header is not `scan,beam,label`.
  explicit LabelsReader(const std::string& path);
  ~LabelsReader();
  LabelsReader(const LabelsReader&) = delete;
  LabelsReader& operator=(const LabelsReader&) = delete;

  /// The next scan's index and its labels (beam b at [b]); false at the end of the file.
  /// \throws InputError naming the line for a malformed row, a scan whose rows are not
  /// together or a beam out of order.
  bool next(std::uint32_t& scan, std::vector<Label>& labels);

  const std::string& path() const;

 private:
  bool readRow(LabelRow& row);

  std::unique_ptr<LineSource> source_;
  LabelRow pending_;
  bool has_pending_ = false;
  std::int64_t last_scan_ = -1;
};

}  // namespace landscape
