#pragma once
// The names of an enum's values for its to_string / from_string (Ceres's style): one table per
// enum, {value, name}, that both read, so a name can never be written one way and parsed another.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace qrl::internal {

template <class E, std::size_t N>
const char* name_of(const std::pair<E, const char*> (&table)[N], E value) {
  for (const auto& [v, name] : table)
    if (v == value) return name;
  return "?";
}

// False (and *value untouched) for a name not in the table.
template <class E, std::size_t N>
bool value_of(const std::pair<E, const char*> (&table)[N], const std::string& text, E* value) {
  for (const auto& [v, name] : table)
    if (text == name) {
      *value = v;
      return true;
    }
  return false;
}

// Every name of the table, in its order (qrl::names_of).
template <class E, std::size_t N>
std::vector<std::string> names_in(const std::pair<E, const char*> (&table)[N]) {
  std::vector<std::string> names;
  for (const auto& entry : table) names.emplace_back(entry.second);
  return names;
}

}  // namespace qrl::internal
