#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tiffio.h>

#include <fstream>

#include "ifd_chain.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/acquisition/storage/tiff_error.hpp"
#include "temp_file.hpp"
#include "tiff_craft.hpp"

namespace pinhole::acquisition::detail {
namespace {

std::vector<std::uint64_t> libtiff_offsets(const std::filesystem::path& path) {
  std::vector<std::uint64_t> offsets;
  TIFF* tif = TIFFOpen(path.c_str(), "r");
  do offsets.push_back(TIFFCurrentDirOffset(tif));
  while (TIFFReadDirectory(tif));
  TIFFClose(tif);
  return offsets;
}

class IfdChain : public testing::TestWithParam<const char*> {};

TEST_P(IfdChain, AgreesWithLibtiffAndFindsNoProblemInAGoodFile) {
  pinhole::test::TempDir dir;
  const auto path = dir.path() / "c.tif";
  test::CraftPage page;
  page.description = std::string(300, 'd');  // tag data stored outside the IFD
  test::craft_tiff(path, test::craft_stack(4, page), GetParam());
  const auto chain = read_ifd_chain(path);
  EXPECT_EQ(chain, libtiff_offsets(path));
  IfdBoundsChecker bounds(path);
  for (std::size_t i = 0; i < chain.size(); ++i) {
    EXPECT_EQ(bounds.problem(chain[i]), "");
    EXPECT_EQ(bounds.next_offset(chain[i]), i + 1 < chain.size() ? chain[i + 1] : 0);
  }
}

TEST_P(IfdChain, TagDataPastTheEndIsFound) {
  pinhole::test::TempDir dir;
  const auto path = dir.path() / "c.tif";
  test::CraftPage page;
  page.description = std::string(300, 'd');
  test::craft_tiff(path, {page}, GetParam());
  // libtiff writes the IFD after the pixels and puts tag data after the IFD entries:
  // cutting the last bytes cuts the description but keeps the entries.
  const auto first = read_ifd_chain(path).front();
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 100);
  IfdBoundsChecker bounds(path);
  EXPECT_NE(bounds.problem(first), "");
  EXPECT_THROW(StackReader{path}, TiffError);
}

INSTANTIATE_TEST_SUITE_P(Storage, IfdChain, testing::Values("w", "wb", "w8"), [](const auto& info) {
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
  try {
    StackReader r(path);
    ADD_FAILURE() << "a looping IFD chain was accepted";
  } catch (const TiffError& e) {
    EXPECT_THAT(e.what(), testing::HasSubstr("the IFD chain loops: IFD 1 points back to IFD 0"));
  }

  const auto junk = dir.write("junk.tif", "this is not a tiff at all");
  EXPECT_THROW(read_ifd_chain(junk), TiffError);
}

}  // namespace
}  // namespace pinhole::acquisition::detail
