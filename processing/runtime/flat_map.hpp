#pragma once

// A hash map for the per-slab bookkeeping (patches by key, half-edges
// waiting for their partner): open addressing with linear probing in one
// array, erase by backward shift, and clear() by bumping a generation. Unlike
// std::unordered_map it allocates no node per key, so a slab with hundreds of
// patches and thousands of edges allocates nothing once the table has grown,
// and clearing it between slabs does not sweep it.

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace pinhole::processing::runtime {

// A 64-bit finaliser (SplitMix64's): FlatMap takes a hash's low bits, so a
// key's bits must reach them.
constexpr std::uint64_t mix_bits(std::uint64_t x) {
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

template <class Key, class Value, class Hash>
class FlatMap {
 public:
  std::size_t size() const { return size_; }
  std::size_t storage_bytes() const { return slots_.capacity() * sizeof(Slot); }

  void clear() {
    size_ = 0;
    if (++generation_ == 0) {  // wrapped (once in 2^32 clears): forget every slot for real
      for (Slot& slot : slots_) slot.generation = 0;
      generation_ = 1;
    }
  }

  // The slot of key's entry: found (inserted = false), or made now with
  // `value`. A slot number is valid until the next insertion or erase.
  struct Found {
    std::size_t slot;
    bool inserted;
  };
  Found try_emplace(const Key& key, const Value& value) {
    if (2 * (size_ + 1) > slots_.size()) grow();
    for (std::size_t i = home(key);; i = next(i)) {
      Slot& slot = slots_[i];
      if (!live(slot)) {
        slot.key = key;
        slot.value = value;
        slot.generation = generation_;
        ++size_;
        return {i, true};
      }
      if (slot.key == key) return {i, false};
    }
  }

  Value& value(std::size_t slot) { return slots_[slot].value; }
  // Key's value, or null when it has none.
  const Value* find(const Key& key) const {
    if (slots_.empty()) return nullptr;
    for (std::size_t i = home(key); live(slots_[i]); i = next(i)) {
      if (slots_[i].key == key) return &slots_[i].value;
    }
    return nullptr;
  }

  void erase(std::size_t slot) {
    std::size_t hole = slot;
    // Backward shift: pull later entries of the probe run into the hole
    // unless that would move them before their home slot.
    for (std::size_t j = next(hole); live(slots_[j]); j = next(j)) {
      const std::size_t h = home(slots_[j].key);
      const bool stays = hole <= j ? (hole < h && h <= j) : (hole < h || h <= j);
      if (stays) continue;
      slots_[hole] = slots_[j];
      hole = j;
    }
    slots_[hole].generation = 0;
    --size_;
  }

 private:
  struct Slot {
    Key key{};
    Value value{};
    std::uint32_t generation = 0;  // live only when equal to generation_ (never 0)
  };
  bool live(const Slot& slot) const { return slot.generation == generation_; }
  std::size_t home(const Key& key) const { return Hash()(key) & (slots_.size() - 1); }
  std::size_t next(std::size_t i) const { return (i + 1) & (slots_.size() - 1); }

  void grow() {
    std::vector<Slot> old = std::move(slots_);
    slots_.assign(old.empty() ? 64 : 2 * old.size(), Slot{});  // all empty: generation 0
    size_ = 0;
    for (const Slot& s : old) {
      if (s.generation == generation_) try_emplace(s.key, s.value);
    }
  }

  std::vector<Slot> slots_;
  std::uint32_t generation_ = 1;
  std::size_t size_ = 0;
};

}  // namespace pinhole::processing::runtime
