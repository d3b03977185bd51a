#pragma once
/// \file labels.h  Per-beam labels: CSV `scan,beam,label` with label static, dynamic or invalid.

#include <cstdint>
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
  std::size_t line = 0;    ///< 1-based line it was read from (0 when made in memory)
};

/// \brief Writes the labels CSV (header `scan,beam,label`) atomically. \throws OutputError.
void writeLabels(const std::string& path, const std::vector<LabelRow>& rows);

/// \brief Reads a labels CSV. \throws InputError naming the file and line (bad header, wrong
/// field count, unknown label, duplicate row).
std::vector<LabelRow> readLabels(const std::string& path);

}  // namespace landscape
