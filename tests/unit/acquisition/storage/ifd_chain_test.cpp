#include <gtest/gtest.h>

#include <fstream>

#include "ifd_chain.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/acquisition/storage/tiff_error.hpp"
#include "temp_file.hpp"
#include "tiff_craft.hpp"

namespace pinhole::acquisition::detail {
namespace {

class IfdChain : public testing::TestWithParam<const char*> {};

TEST_P(IfdChain, RelinkReordersWhatReadersSee) {
  pinhole::test::TempDir dir;
  const auto path = dir.path() / "c.tif";
  test::craft_tiff(path, test::craft_stack(4), GetParam());
  const auto chain = read_ifd_chain(path);
  ASSERT_EQ(chain.size(), 4u);
  relink_ifd_chain(path, {chain[3], chain[1], chain[0], chain[2]});
  EXPECT_EQ(read_ifd_chain(path), (std::vector<std::uint64_t>{chain[3], chain[1], chain[0], chain[2]}));
  StackReader r(path);
  ASSERT_EQ(r.info().size_z, 4);
  test::expect_pattern(r.read_plane(0, 0), 3, 0);
  test::expect_pattern(r.read_plane(0, 1), 1, 0);
  test::expect_pattern(r.read_plane(0, 2), 0, 0);
  test::expect_pattern(r.read_plane(0, 3), 2, 0);

  relink_ifd_chain(path, {chain[2]});
  EXPECT_EQ(StackReader(path).info().size_z, 1);
}

INSTANTIATE_TEST_SUITE_P(Storage, IfdChain, testing::Values("w", "wb", "w8"),
                         [](const auto& info) {
                           return std::string(info.param) == "w" ? "classic" : std::string(info.param) == "wb" ? "big_endian" : "bigtiff";
                         });

TEST(IfdChainErrors, LoopAndGarbage) {
  pinhole::test::TempDir dir;
  const auto path = dir.path() / "c.tif";
  test::craft_tiff(path, test::craft_stack(2), "w");
  const auto chain = read_ifd_chain(path);
  // Point the second IFD back at the first (classic little-endian layout).
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(static_cast<std::streamoff>(chain[1]));
    unsigned char count[2];
    f.read(reinterpret_cast<char*>(count), 2);
    const std::uint64_t next_field = chain[1] + 2 + 12 * (count[0] | (count[1] << 8));
    f.seekp(static_cast<std::streamoff>(next_field));
    const std::uint32_t back = static_cast<std::uint32_t>(chain[0]);
    f.write(reinterpret_cast<const char*>(&back), 4);
  }
  EXPECT_THROW(read_ifd_chain(path), TiffError);
  EXPECT_THROW(StackReader{path}, TiffError);

  const auto junk = dir.write("junk.tif", "this is not a tiff at all");
  EXPECT_THROW(read_ifd_chain(junk), TiffError);
  EXPECT_THROW(relink_ifd_chain(path, {chain[0], chain[0]}), TiffError) << "an IFD twice would make a loop";
}

}  // namespace
}  // namespace pinhole::acquisition::detail
