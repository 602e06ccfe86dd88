#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "runtime/flat_map.hpp"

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
    const auto [slot, inserted] = index_.try_emplace(key, int(keys_.size()));
    if (inserted) {
      keys_.push_back(key);
      parent_.push_back(int(parent_.size()));
    }
    return index_.value(slot);
  }
  int node(std::uint64_t key) const {
    const int* n = index_.find(key);
    if (!n) {
      throw std::out_of_range("LabelForest: no label " + std::to_string(std::uint32_t(key)) +
                              " of slice " + std::to_string(slice_of(key)));
    }
    return *n;
  }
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
  struct KeyHash {
    std::size_t operator()(std::uint64_t key) const { return std::size_t(runtime::mix_bits(key)); }
  };
  // A flat map: a node per label (two or more per slice) allocates nothing
  // once the table has grown.
  runtime::FlatMap<std::uint64_t, int, KeyHash> index_;
  std::vector<std::uint64_t> keys_;
  mutable std::vector<int> parent_;
};

}  // namespace pinhole::processing::mc
