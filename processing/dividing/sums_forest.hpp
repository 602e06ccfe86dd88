#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "dividing/object_sums.hpp"

namespace pinhole::processing::dividing {

// Union-find whose members each carry ObjectSums, added to without a find
// (what a set holds is the total over its members, totals()), and whose sets
// carry the smallest key of their members (the scan order of their first
// piece: objects are numbered by it).
class SumsForest {
 public:
  int create(std::uint64_t key) {
    parent_.push_back(int(parent_.size()));
    key_.push_back(key);
    sums_.emplace_back();
    return int(parent_.size()) - 1;
  }
  int find(int x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  // The root of the joined set: the one with the smaller key.
  int unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return a;
    if (key_[b] < key_[a]) std::swap(a, b);
    parent_[b] = a;
    return a;
  }
  ObjectSums& member(int x) { return sums_[x]; }
  bool is_root(int x) const { return parent_[x] == x; }
  std::uint64_t root_key(int root) const { return key_[root]; }
  // Per member: the total of its set when it is a root, else nothing.
  std::vector<ObjectSums> totals() {
    std::vector<ObjectSums> total(sums_.size());
    for (int x = 0; x < size(); ++x) total[std::size_t(find(x))].add(sums_[x]);
    return total;
  }
  int size() const { return int(parent_.size()); }
  void clear() {
    parent_.clear();
    key_.clear();
    sums_.clear();
  }

 private:
  std::vector<int> parent_;
  std::vector<std::uint64_t> key_;
  std::vector<ObjectSums> sums_;
};

}  // namespace pinhole::processing::dividing
