// The spill store (slice_store.hpp): slices back as kept, in any order, from
// strided views too; clear errors for a directory that takes no file and for
// reads that do not match what was kept.

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "pinhole/processing/slice_store.hpp"

namespace pinhole::processing {
namespace {

TEST(SpillStore, GivesBackEverySliceAsKeptInAnyOrder) {
  constexpr int kW = 37, kH = 11;
  auto store = make_spill_store(::testing::TempDir());
  std::vector<std::vector<std::uint16_t>> slices;
  for (int k = 0; k < 5; ++k) {
    std::vector<std::uint16_t> s(kW * kH);
    std::iota(s.begin(), s.end(), std::uint16_t(1000 * k));
    slices.push_back(s);
  }
  for (int k : {3, 0, 4, 1, 2}) store->keep(k, SliceView{kW, kH, 16, slices[k].data(), 0});
  for (int k : {2, 4, 0, 3, 1, 4}) {
    std::vector<std::uint16_t> back(kW * kH);
    store->load(k, back.data(), back.size() * 2);
    EXPECT_EQ(back, slices[k]) << "slice " << k;
  }
}

TEST(SpillStore, LoadsAPartOfASlice) {
  constexpr int kW = 6, kH = 5;
  std::vector<std::uint8_t> s(kW * kH);
  std::iota(s.begin(), s.end(), std::uint8_t(1));
  auto store = make_spill_store(::testing::TempDir());
  store->keep(0, SliceView{kW, kH, 8, std::vector<std::uint8_t>(kW * kH, 9).data(), 0});
  store->keep(1, SliceView{kW, kH, 8, s.data(), 0});
  std::vector<std::uint8_t> rows(2 * kW, 0);
  store->load_part(1, 2 * kW, rows.data(), rows.size());  // rows 2 and 3
  EXPECT_EQ(rows, std::vector<std::uint8_t>(s.begin() + 2 * kW, s.begin() + 4 * kW));
  store->load_part(1, kW * kH, rows.data(), 0);  // nothing, at the end
  EXPECT_THROW(store->load_part(1, 4 * kW, rows.data(), 2 * kW), std::runtime_error);  // past the end
  EXPECT_THROW(store->load_part(2, 0, rows.data(), kW), std::runtime_error);           // never kept
}

TEST(SpillStore, PacksAStridedSlice) {
  constexpr int kW = 5, kH = 3, kStride = 8;
  std::vector<std::uint8_t> padded(kStride * kH, 0xee);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) padded[y * kStride + x] = std::uint8_t(10 * y + x);
  }
  auto store = make_spill_store(::testing::TempDir());
  store->keep(0, SliceView{kW, kH, 8, padded.data(), kStride});
  std::vector<std::uint8_t> back(kW * kH);
  store->load(0, back.data(), back.size());
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) EXPECT_EQ(back[y * kW + x], 10 * y + x);
  }
}

TEST(SpillStore, RefusesADirectoryThatTakesNoFileWithItsName) {
  const std::string missing = ::testing::TempDir() + "/no-such-dir/deeper";
  try {
    make_spill_store(missing);
    FAIL() << "a spill store in a missing directory";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
}

TEST(SpillStore, RefusesReadsThatDoNotMatchWhatWasKept) {
  std::vector<std::uint8_t> s(16, 7);
  auto store = make_spill_store(::testing::TempDir());
  store->keep(0, SliceView{4, 4, 8, s.data(), 0});
  std::vector<std::uint8_t> back(32);
  EXPECT_THROW(store->load(0, back.data(), 32), std::runtime_error);  // wrong size
  EXPECT_THROW(store->load(3, back.data(), 16), std::runtime_error);  // never kept
  EXPECT_THROW(store->keep(1, SliceView{4, 2, 8, s.data(), 0}), std::runtime_error);  // another size
}

}  // namespace
}  // namespace pinhole::processing
