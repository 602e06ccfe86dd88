// join_time_points: the points' planes in XYCZT order with TheT and DeltaT,
// BigTIFF above the limit, and stacks that do not agree refused;
// complete_joined_stack: a whole joined stack found, one cut anywhere not.

#include "pinhole/acquisition/storage/time_series_stack.hpp"

#include <gtest/gtest.h>
#include <tiffio.h>

#include <cstring>
#include <fstream>
#include <pugixml.hpp>

#include "pinhole/acquisition/storage/ome_tiff_writer.hpp"
#include "storage_fixtures.hpp"
#include "temp_file.hpp"

namespace pinhole::acquisition {
namespace {

using drivers::PixelFormat;
using test::make_frame;
using test::make_layout;

// Point t's stack: the pattern plus t in every sample, so each point's planes are its own.
std::filesystem::path point_stack(const std::filesystem::path& dir, int t, const StackLayout& L) {
  const auto path = dir / ("p" + std::to_string(t) + ".ome.tif");
  OmeTiffWriter writer(path, L, {TiffCompression::None, BigTiffMode::Auto, "pinhole-test", false});
  for (int z = 0; z < L.size_z; ++z) {
    for (int c = 0; c < L.size_c; ++c) {
      drivers::Frame f = make_frame(L, z, c);
      for (auto& b : f.pixels) b = static_cast<std::uint8_t>(b + t);
      writer.write(f);
    }
  }
  EXPECT_TRUE(writer.close().complete);
  return path;
}

std::vector<std::uint8_t> plane_of(TIFF* tif, int ifd) {
  EXPECT_EQ(TIFFSetDirectory(tif, static_cast<tdir_t>(ifd)), 1);
  std::vector<std::uint8_t> out(static_cast<std::size_t>(TIFFStripSize(tif)) *
                                TIFFNumberOfStrips(tif));
  std::size_t at = 0;
  for (std::uint32_t s = 0; s < TIFFNumberOfStrips(tif); ++s) {
    const tmsize_t n = TIFFReadEncodedStrip(tif, s, out.data() + at, -1);
    EXPECT_GT(n, 0);
    at += static_cast<std::size_t>(n);
  }
  out.resize(at);
  return out;
}

TEST(TimeSeriesStack, PlanesInXyczOrderWithTheirTimes) {
  pinhole::test::TempDir dir;
  const StackLayout L = make_layout(37, 29, PixelFormat::Mono8, 5, 2);
  std::vector<std::filesystem::path> stacks;
  for (int t = 0; t < 3; ++t) stacks.push_back(point_stack(dir.path(), t, L));
  const auto out = dir.path() / "series.ome.tif";
  const JoinedStack joined = join_time_points(stacks, {0.0, 30.0, 60.0}, out);
  EXPECT_EQ(joined.points, 3);
  EXPECT_EQ(joined.size_z, 5);
  EXPECT_EQ(joined.size_c, 2);
  EXPECT_FALSE(joined.bigtiff);
  EXPECT_FALSE(std::filesystem::exists(out.string() + ".partial"));

  TIFF* tif = TIFFOpen(out.c_str(), "r");
  ASSERT_NE(tif, nullptr);
  EXPECT_EQ(TIFFNumberOfDirectories(tif), 30);
  for (int t = 0; t < 3; ++t) {
    for (int z = 0; z < 5; ++z) {
      for (int c = 0; c < 2; ++c) {
        drivers::Frame f = make_frame(L, z, c);
        for (auto& b : f.pixels) b = static_cast<std::uint8_t>(b + t);
        EXPECT_EQ(plane_of(tif, (t * 5 + z) * 2 + c), f.pixels) << t << " " << z << " " << c;
      }
    }
  }
  ASSERT_EQ(TIFFSetDirectory(tif, 0), 1);
  char* description = nullptr;
  ASSERT_EQ(TIFFGetField(tif, TIFFTAG_IMAGEDESCRIPTION, &description), 1);
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(description));
  TIFFClose(tif);
  const pugi::xml_node pixels = doc.child("OME").child("Image").child("Pixels");
  EXPECT_EQ(pixels.attribute("SizeT").as_int(), 3);
  EXPECT_STREQ(pixels.attribute("DimensionOrder").value(), "XYCZT");
  int tiff_data = 0, planes = 0;
  for (pugi::xml_node td : pixels.children("TiffData")) {
    EXPECT_EQ(td.attribute("IFD").as_int(),
              (td.attribute("FirstT").as_int() * 5 + td.attribute("FirstZ").as_int()) * 2 +
                  td.attribute("FirstC").as_int());
    ++tiff_data;
  }
  for (pugi::xml_node p : pixels.children("Plane")) {
    const int t = p.attribute("TheT").as_int(), z = p.attribute("TheZ").as_int(),
              c = p.attribute("TheC").as_int();
    // The point's start plus the plane's own time in its stack (make_frame: 0.5 z + 0.1 c).
    EXPECT_NEAR(p.attribute("DeltaT").as_double(), 30.0 * t + 0.5 * z + 0.1 * c, 1e-9);
    EXPECT_STREQ(p.attribute("DeltaTUnit").value(), "s");
    ++planes;
  }
  EXPECT_EQ(tiff_data, 30);
  EXPECT_EQ(planes, 30);
  // Every TiffData precedes every Plane, as the schema orders them.
  bool seen_plane = false;
  for (pugi::xml_node n : pixels.children()) {
    if (std::string(n.name()) == "Plane") seen_plane = true;
    if (std::string(n.name()) == "TiffData") {
      EXPECT_FALSE(seen_plane);
    }
  }
}

TEST(TimeSeriesStack, BigTiffAboveTheLimit) {
  pinhole::test::TempDir dir;
  const StackLayout L = make_layout(16, 12, PixelFormat::Mono8, 3, 1);
  const std::vector<std::filesystem::path> stacks{point_stack(dir.path(), 0, L),
                                                  point_stack(dir.path(), 1, L)};
  const auto out = dir.path() / "big.ome.tif";
  EXPECT_TRUE(join_time_points(stacks, {0.0, 10.0}, out, 1000).bigtiff);
  std::ifstream in(out, std::ios::binary);
  char header[4];
  in.read(header, 4);
  EXPECT_EQ(header[2], 43);  // BigTIFF's version number
  const auto found = complete_joined_stack(out);
  ASSERT_TRUE(found);
  EXPECT_TRUE(found->bigtiff);
  EXPECT_EQ(found->points, 2);
  const auto size = std::filesystem::file_size(out);
  std::filesystem::resize_file(out, size - 1);  // the last directory's last value cut short
  EXPECT_FALSE(complete_joined_stack(out));
}

TEST(TimeSeriesStack, StacksThatDoNotAgreeAreRefused) {
  pinhole::test::TempDir dir;
  const auto a = point_stack(dir.path(), 0, make_layout(16, 12, PixelFormat::Mono8, 3, 1));
  const auto b = point_stack(dir.path(), 1, make_layout(16, 12, PixelFormat::Mono8, 4, 1));
  EXPECT_THROW(join_time_points({a, b}, {0.0, 10.0}, dir.path() / "x.ome.tif"),
               std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "x.ome.tif"));
  EXPECT_THROW(join_time_points({}, {}, dir.path() / "x.ome.tif"), std::invalid_argument);
  EXPECT_THROW(join_time_points({a}, {0.0, 1.0}, dir.path() / "x.ome.tif"), std::invalid_argument);
}

TEST(TimeSeriesStack, OnlyAWholeJoinedStackIsFoundComplete) {
  pinhole::test::TempDir dir;
  const StackLayout L = make_layout(37, 29, PixelFormat::Mono8, 4, 2);
  std::vector<std::filesystem::path> stacks;
  for (int t = 0; t < 3; ++t) stacks.push_back(point_stack(dir.path(), t, L));
  const auto out = dir.path() / "series.ome.tif";
  EXPECT_FALSE(complete_joined_stack(out));  // not there yet
  join_time_points(stacks, {0.0, 30.0, 60.0}, out);
  const auto found = complete_joined_stack(out);
  ASSERT_TRUE(found);
  EXPECT_EQ(found->points, 3);
  EXPECT_EQ(found->size_z, 4);
  EXPECT_EQ(found->size_c, 2);
  EXPECT_EQ(complete_joined_stack(stacks.front())->points, 1);  // a point's stack: T = 1

  // Cut short anywhere from the first plane's pixels to the last byte: never found whole.
  const auto size = std::filesystem::file_size(out);
  std::ifstream in(out, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto cut = dir.path() / "cut.ome.tif";
  int tried = 0;
  for (std::uintmax_t keep = size - 1; keep > 2048; keep -= 1 + keep / 9, ++tried) {
    std::ofstream(cut, std::ios::binary | std::ios::trunc)
        .write(bytes.data(), static_cast<std::streamsize>(keep));
    EXPECT_FALSE(complete_joined_stack(cut)) << "cut at " << keep << " of " << size;
  }
  EXPECT_GT(tried, 20);

  remove_point_stacks(stacks);
  for (const auto& p : stacks) EXPECT_FALSE(std::filesystem::exists(p)) << p;
  EXPECT_TRUE(complete_joined_stack(out));
}

}  // namespace
}  // namespace pinhole::acquisition
