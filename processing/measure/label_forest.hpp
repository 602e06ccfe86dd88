#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

namespace pinhole::processing::mc {

// Union-find over the 2-D component labels of all slices, keyed by
// (slice, label). The representative of a set is always its smallest key, so
// the partition *and* the representatives are the same whatever order the
// unions come in - the measurement does not depend on slice arrival order.
class LabelForest {
 public:
  static std::uint64_t key(int slice, int label) {
    return (std::uint64_t(std::uint32_t(slice + 1)) << 32) | std::uint32_t(label);
  }
  static int slice_of(std::uint64_t key) { return int(key >> 32) - 1; }

  // Adds a singleton (no-op if present); returns its node index.
  int add(std::uint64_t key) {
    auto [it, inserted] = index_.try_emplace(key, int(keys_.size()));
    if (inserted) {
      keys_.push_back(key);
      parent_.push_back(int(parent_.size()));
    }
    return it->second;
  }
  int node(std::uint64_t key) const { return index_.at(key); }
  std::uint64_t key_of(int node) const { return keys_[node]; }
  std::size_t size() const { return keys_.size(); }

  int find(int n) const {
    while (parent_[n] != n) {
      parent_[n] = parent_[parent_[n]];  // path halving
      n = parent_[n];
    }
    return n;
  }
  std::uint64_t root_key(std::uint64_t key) const { return keys_[find(node(key))]; }

  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (keys_[a] < keys_[b]) {
      parent_[b] = a;
    } else {
      parent_[a] = b;
    }
  }

 private:
  std::unordered_map<std::uint64_t, int> index_;
  std::vector<std::uint64_t> keys_;
  mutable std::vector<int> parent_;
};

}  // namespace pinhole::processing::mc
