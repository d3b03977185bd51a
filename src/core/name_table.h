#pragma once
// Private: the names of an enum's values, one table per enum, for its name, its inverse and the
// list the CLI offers (formatName, pointsFrameName, ...).

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace landscape {

template <typename E>
using NameTable = std::vector<std::pair<E, std::string>>;

/// The name of `value` in `table`, or `fallback`.
template <typename E>
std::string nameIn(const NameTable<E>& table, E value, const std::string& fallback) {
  for (const auto& [v, name] : table)
    if (v == value) return name;
  return fallback;
}

/// Every name of `table`, in its order.
template <typename E>
std::vector<std::string> namesIn(const NameTable<E>& table) {
  std::vector<std::string> names;
  for (const auto& entry : table) names.push_back(entry.second);
  return names;
}

/// The value named `name`. \throws std::invalid_argument "unknown <what> '<shown>'" (`shown`:
/// the name as the user wrote it, when `name` was normalised; else `name`).
template <typename E>
E valueIn(const NameTable<E>& table, const std::string& name, const std::string& what,
          const std::string& shown = {}) {
  for (const auto& [v, n] : table)
    if (n == name) return v;
  throw std::invalid_argument("unknown " + what + " '" + (shown.empty() ? name : shown) + "'");
}

/// The value named `name`. \throws std::invalid_argument "unknown <what> '<name>' (<every name>)".
template <typename E>
E valueListed(const NameTable<E>& table, const std::string& name, const std::string& what) {
  for (const auto& [v, n] : table)
    if (n == name) return v;
  std::string names;
  for (const auto& entry : table) names += (names.empty() ? "" : ", ") + entry.second;
  throw std::invalid_argument("unknown " + what + " '" + name + "' (" + names + ")");
}

}  // namespace landscape
