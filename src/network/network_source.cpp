#include "network/network_source.hpp"

#include <algorithm>
#include <cstring>

namespace qrl::internal {

void NetworkLines::record(std::vector<Run>& runs, long long line) {
  if (!runs.empty() && runs.back().line + static_cast<long long>(runs.back().count) == line) {
    ++runs.back().count;
    return;
  }
  const std::size_t next = runs.empty() ? 0 : runs.back().first + runs.back().count;
  runs.push_back({next, line, 1});
}

long long NetworkLines::line_of(const char* item, std::size_t index) const {
  const std::vector<Run>* runs = std::strcmp(item, "particle") == 0 ? &particles
                                 : std::strcmp(item, "bond") == 0   ? &bonds
                                 : std::strcmp(item, "angle") == 0  ? &angles
                                                                    : nullptr;
  if (runs == nullptr) return 0;
  // The last run that starts at or before `index`.
  const auto after = std::upper_bound(runs->begin(), runs->end(), index,
                                      [](std::size_t i, const Run& run) { return i < run.first; });
  if (after == runs->begin()) return 0;
  const Run& run = *(after - 1);
  if (index - run.first >= run.count) return 0;  // added after reading
  return run.line + static_cast<long long>(index - run.first);
}

std::string located_message(const std::string& source, const NetworkLines& lines,
                            const NetworkItemError& error) {
  const long long line = lines.line_of(error.item, error.index);
  return source + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + error.what();
}

}  // namespace qrl::internal
