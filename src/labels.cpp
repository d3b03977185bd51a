#include "landscape/labels.h"

#include <algorithm>
#include <string_view>

#include "landscape/atomic_output.h"
#include "landscape/error.h"
#include "landscape/line_source.h"

namespace landscape {

const char* labelName(Label label) {
  switch (label) {
    case Label::Static: return "static";
    case Label::Dynamic: return "dynamic";
    case Label::Invalid: return "invalid";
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

std::vector<LabelRow> readLabels(const std::string& path) {
  LineSource source(path);
  std::string_view line;
  if (!source.next(line)) throw InputError(path, 0, "empty file");
  if (line != "scan,beam,label") throw InputError(path, 1, "header must be 'scan,beam,label'");
  std::vector<LabelRow> rows;
  while (source.next(line)) {
    if (line.empty()) continue;
    const auto a = line.find(','), b = line.find(',', a == std::string_view::npos ? a : a + 1);
    if (a == std::string_view::npos || b == std::string_view::npos || line.find(',', b + 1) != std::string_view::npos)
      throw InputError(path, source.lineNumber(), "expected 3 comma-separated fields 'scan,beam,label'");
    LabelRow row;
    row.scan = static_cast<std::uint32_t>(parseCount(line.substr(0, a), source, "scan"));
    row.beam = static_cast<std::uint32_t>(parseCount(line.substr(a + 1, b - a - 1), source, "beam"));
    const std::string_view name = line.substr(b + 1);
    if (name == "static") row.label = Label::Static;
    else if (name == "dynamic") row.label = Label::Dynamic;
    else if (name == "invalid") row.label = Label::Invalid;
    else throw InputError(path, source.lineNumber(), "label '" + std::string(name.substr(0, 20)) + "' is not static, dynamic or invalid");
    row.line = source.lineNumber();
    rows.push_back(row);
  }
  return rows;
}

}  // namespace landscape
