// FlatMap (runtime/flat_map.hpp): the same contents and lookups as
// std::unordered_map under random insertions, erasures and clears, with a hash that collides
// on purpose so that probe runs wrap round the table and erasures shift.

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <unordered_map>

#include "runtime/flat_map.hpp"

namespace pinhole::processing::runtime {
namespace {

struct FewBuckets {  // 8 distinct hashes: long runs, wrapping at the table's end
  std::size_t operator()(std::uint64_t k) const { return std::size_t(k % 8) * 9 + 60; }
};
struct Mixed {
  std::size_t operator()(std::uint64_t k) const { return std::size_t(mix_bits(k)); }
};

template <class Hash>
void check_against_unordered_map(std::uint64_t seed) {
  FlatMap<std::uint64_t, int, Hash> map;
  std::unordered_map<std::uint64_t, int> reference;
  std::mt19937_64 rng(seed);
  for (int step = 0; step < 20000; ++step) {
    const std::uint64_t key = rng() % 300;
    const int op = int(rng() % 100);
    if (op < 1) {
      map.clear();
      reference.clear();
    } else if (op < 60) {
      const auto [slot, inserted] = map.try_emplace(key, step);
      const auto [it, ref_inserted] = reference.try_emplace(key, step);
      ASSERT_EQ(inserted, ref_inserted) << "step " << step;
      ASSERT_EQ(map.value(slot), it->second) << "step " << step;
    } else {
      // Erase through a lookup, as SlabEdgePairs does on an edge's second half.
      const auto [slot, inserted] = map.try_emplace(key, -1);
      if (inserted) {
        ASSERT_EQ(reference.count(key), 0u);
      } else {
        ASSERT_EQ(map.value(slot), reference.at(key));
      }
      map.erase(slot);
      reference.erase(key);
    }
    ASSERT_EQ(map.size(), reference.size()) << "step " << step;
    // find() answers as the reference does, for a key in it or not.
    const std::uint64_t probe = rng() % 300;
    const int* found = map.find(probe);
    const auto it = reference.find(probe);
    ASSERT_EQ(found != nullptr, it != reference.end()) << "step " << step;
    if (found) {
      ASSERT_EQ(*found, it->second) << "step " << step;
    }
  }
  for (const auto& [key, value] : reference) {
    const auto [slot, inserted] = map.try_emplace(key, -1);
    EXPECT_FALSE(inserted);
    EXPECT_EQ(map.value(slot), value);
  }
}

TEST(FlatMap, MatchesUnorderedMapWithCollidingHashes) {
  for (std::uint64_t seed : {1, 2, 3}) check_against_unordered_map<FewBuckets>(seed);
}

TEST(FlatMap, MatchesUnorderedMapWithAMixingHash) {
  for (std::uint64_t seed : {4, 5}) check_against_unordered_map<Mixed>(seed);
}

TEST(FlatMap, ClearForgetsEverythingAndKeepsWorking) {
  FlatMap<std::uint64_t, int, Mixed> map;
  EXPECT_EQ(map.find(7), nullptr);  // no table yet
  for (int round = 0; round < 50; ++round) {
    for (std::uint64_t k = 0; k < 100; ++k) EXPECT_TRUE(map.try_emplace(k, round).inserted);
    EXPECT_EQ(map.size(), 100u);
    map.clear();
    EXPECT_EQ(map.size(), 0u);
    EXPECT_EQ(map.find(42), nullptr);
  }
}

}  // namespace
}  // namespace pinhole::processing::runtime
