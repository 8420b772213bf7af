#pragma once
// Disjoint sets of particles (union–find with path halving): which particles springs join.
// Each set's representative is its smallest member, so numbering sets by representative follows
// the particle order (deterministic, whatever order the joins came in).
#include <algorithm>
#include <vector>

namespace qrl::internal {

class DisjointSets {
 public:
  explicit DisjointSets(int elements) : parent_(static_cast<size_t>(elements)) {
    for (size_t p = 0; p < parent_.size(); ++p) parent_[p] = static_cast<int>(p);
  }
  int find(int p) {
    while (parent_[size_t(p)] != p) p = parent_[size_t(p)] = parent_[size_t(parent_[size_t(p)])];
    return p;
  }
  void join(int a, int b) {
    a = find(a);
    b = find(b);
    parent_[size_t(std::max(a, b))] = std::min(a, b);
  }
  // The sets with at least `min_size` members, each sorted ascending, ordered by smallest member.
  std::vector<std::vector<int>> sets(size_t min_size = 1) {
    std::vector<int> set_of(parent_.size(), -1);
    std::vector<std::vector<int>> out;
    for (int p = 0; p < static_cast<int>(parent_.size()); ++p) {
      const int root = find(p);
      if (set_of[size_t(root)] < 0) {
        set_of[size_t(root)] = static_cast<int>(out.size());
        out.emplace_back();
      }
      out[size_t(set_of[size_t(root)])].push_back(p);
    }
    out.erase(std::remove_if(out.begin(), out.end(), [&](const auto& s) { return s.size() < min_size; }),
              out.end());
    return out;
  }

 private:
  std::vector<int> parent_;
};

}  // namespace qrl::internal
