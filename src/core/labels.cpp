#include "landscape/core/labels.h"

#include <algorithm>
#include <limits>
#include <string_view>

#include "core/atomic_output.h"
#include "core/line_source.h"
#include "landscape/core/error.h"

namespace landscape {

const char* labelName(Label label) {
  switch (label) {
    case Label::Static:
      return "static";
    case Label::Dynamic:
      return "dynamic";
    case Label::Invalid:
      return "invalid";
  }
  return "invalid";
}

void writeLabels(const std::string& path, const std::vector<LabelRow>& rows) {
  std::string text = "scan,beam,label\n";
  text.reserve(text.size() + rows.size() * 16);
  for (const auto& r : rows) {
    text += std::to_string(r.scan);
    text += ',';
    text += std::to_string(r.beam);
    text += ',';
    text += labelName(r.label);
    text += '\n';
  }
  writeTextAtomic(path, text);
}

namespace {

/// One `scan,beam,label` row of `line`. \throws InputError naming the line.
LabelRow parseRow(std::string_view line, const LineSource& source) {
  const auto a = line.find(','), b = line.find(',', a == std::string_view::npos ? a : a + 1);
  if (a == std::string_view::npos || b == std::string_view::npos ||
      line.find(',', b + 1) != std::string_view::npos)
    throw InputError(source.path(), source.lineNumber(),
                     "expected 3 comma-separated fields 'scan,beam,label'");
  LabelRow row;
  // indices are uint32: a larger one wrapped (scan 4294967296 became scan 0, issue #21)
  const auto index = [&](std::string_view text, const char* what) {
    const std::size_t v = parseCount(text, source, what);
    if (v > std::numeric_limits<std::uint32_t>::max())
      throw InputError(source.path(), source.lineNumber(),
                       std::string(what) + " index " + std::string(text.substr(0, 24)) +
                           " is out of range (at most 4294967295)");
    return static_cast<std::uint32_t>(v);
  };
  row.scan = index(line.substr(0, a), "scan");
  row.beam = index(line.substr(a + 1, b - a - 1), "beam");
  const std::string_view name = line.substr(b + 1);
  if (name == "static")
    row.label = Label::Static;
  else if (name == "dynamic")
    row.label = Label::Dynamic;
  else if (name == "invalid")
    row.label = Label::Invalid;
  else
    throw InputError(source.path(), source.lineNumber(),
                     "label '" + std::string(name.substr(0, 20)) + "' is not static, dynamic or invalid");
  row.line = source.lineNumber();
  return row;
}

void readHeader(LineSource& source) {
  std::string_view line;
  if (!source.next(line)) throw InputError(source.path(), 0, "empty file");
  if (line != "scan,beam,label") throw InputError(source.path(), 1, "header must be 'scan,beam,label'");
}

}  // namespace

std::vector<LabelRow> readLabels(const std::string& path) {
  LineSource source(path);
  readHeader(source);
  std::vector<LabelRow> rows;
  std::string_view line;
  while (source.next(line))
    if (!line.empty()) rows.push_back(parseRow(line, source));
  return rows;
}

LabelsReader::LabelsReader(const std::string& path) : source_(std::make_unique<LineSource>(path)) {
  readHeader(*source_);
}

LabelsReader::~LabelsReader() = default;

const std::string& LabelsReader::path() const { return source_->path(); }

bool LabelsReader::readRow(LabelRow& row) {
  std::string_view line;
  while (source_->next(line))
    if (!line.empty()) {
      row = parseRow(line, *source_);
      return true;
    }
  return false;
}

bool LabelsReader::next(std::uint32_t& scan, std::vector<Label>& labels) {
  LabelRow row;
  if (has_pending_)
    row = pending_;
  else if (!readRow(row))
    return false;
  has_pending_ = false;
  if (static_cast<std::int64_t>(row.scan) <= last_scan_)
    throw InputError(path(), row.line,
                     "rows of scan " + std::to_string(row.scan) + " are not together in scan order");
  scan = row.scan;
  last_scan_ = row.scan;
  labels.clear();
  for (;;) {
    if (row.beam != labels.size())
      throw InputError(path(), row.line,
                       "beam " + std::to_string(row.beam) + " of scan " + std::to_string(row.scan) +
                           " out of order (expected " + std::to_string(labels.size()) + ")");
    labels.push_back(row.label);
    if (!readRow(row)) return true;
    if (row.scan != scan) {
      pending_ = row;
      has_pending_ = true;
      return true;
    }
  }
}

}  // namespace landscape
