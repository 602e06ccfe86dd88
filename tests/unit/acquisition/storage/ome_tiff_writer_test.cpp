// OmeTiffWriter on its own: what it refuses, what it leaves on disk, and what
// the file holds at the TIFF level (IFD order, tags, OME-XML).

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <pugixml.hpp>
#include <sys/resource.h>
#include <tiffio.h>

#include <csignal>
#include <fstream>

#include "ome_xml.hpp"
#include "pinhole/acquisition/storage/ome_tiff_writer.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/acquisition/storage/tiff_error.hpp"
#include "storage_fixtures.hpp"
#include "temp_file.hpp"

namespace pinhole::acquisition {
namespace {

using drivers::PixelFormat;
using test::make_frame;
using test::make_layout;
using testing::HasSubstr;

#define EXPECT_INVALID(stmt, text)                                        \
  EXPECT_THAT([&] { stmt; }, testing::ThrowsMessage<std::invalid_argument>(HasSubstr(text)))

class WriterTest : public testing::Test {
 protected:
  pinhole::test::TempDir dir;
  std::filesystem::path path = dir.path() / "s.ome.tif";
  StackLayout layout = make_layout(16, 8, PixelFormat::Mono16, 4, 2);
};

TEST_F(WriterTest, RejectsFramesThatDoNotFit) {
  OmeTiffWriter w(path, layout);
  auto f = make_frame(layout, 0, 0);
  f.width = 15;
  EXPECT_INVALID(w.write(f), "size 15x8 differs from the stack's 16x8");
  f = make_frame(layout, 0, 0);
  f.format = PixelFormat::Mono8;
  EXPECT_INVALID(w.write(f), "pixel format Mono8 differs from the stack's Mono16");
  f = make_frame(layout, 0, 0);
  f.pixels.pop_back();
  EXPECT_INVALID(w.write(f), "255 pixel bytes, expected 256");
  f = make_frame(layout, 0, 0);
  f.meta.grid_index = 4;
  EXPECT_INVALID(w.write(f), "grid index outside 0..3");
  f.meta.grid_index = -1;
  EXPECT_INVALID(w.write(f), "grid index outside 0..3");
  f = make_frame(layout, 0, 0);
  f.meta.channel_index = 2;
  EXPECT_INVALID(w.write(f), "channel index outside 0..1");
  f = make_frame(layout, 0, 0);
  f.meta.channel = "red";
  EXPECT_INVALID(w.write(f), "channel \"red\" but channel index 0 is \"green\"");
  EXPECT_EQ(w.planes_written(), 0);

  w.write(make_frame(layout, 1, 1));
  EXPECT_INVALID(w.write(make_frame(layout, 1, 1)), "(z=1, c=1) rejected: this plane was already written");
  EXPECT_EQ(w.planes_written(), 1);
  EXPECT_TRUE(w.has_plane(1, 1));
  EXPECT_FALSE(w.has_plane(1, 0));
}

TEST_F(WriterTest, MessageNamesTheFile) {
  OmeTiffWriter w(path, layout);
  auto f = make_frame(layout, 0, 0);
  f.width = 1;
  EXPECT_INVALID(w.write(f), path.string());
}

TEST_F(WriterTest, AFrameWithoutChannelNameIsPlacedByIndex) {
  OmeTiffWriter w(path, layout);
  auto f = make_frame(layout, 2, 1);
  f.meta.channel.clear();
  w.write(f);
  EXPECT_TRUE(w.has_plane(2, 1));
}

TEST_F(WriterTest, RejectsBadLayouts) {
  StackLayout L = layout;
  L.size_c = 3;
  EXPECT_INVALID(OmeTiffWriter(path, L), "size_c is 3 but 2 channels are described");
  L = layout;
  L.pixel_x_um = 0;
  EXPECT_INVALID(OmeTiffWriter(path, L), "pixel_x_um must be > 0");
  L = layout;
  L.step_z_um = -1;
  EXPECT_INVALID(OmeTiffWriter(path, L), "step_z_um must be > 0");
  L = layout;
  L.channels[1].name = "green";
  EXPECT_INVALID(OmeTiffWriter(path, L), "channel name \"green\" is used twice");
  L = layout;
  L.width = 0;
  EXPECT_INVALID(OmeTiffWriter(path, L), "width and height must be > 0");
}

TEST_F(WriterTest, CannotCreateInAMissingFolder) {
  EXPECT_THROW(OmeTiffWriter(dir.path() / "no" / "such" / "dir" / "s.ome.tif", layout), TiffError);
}

TEST_F(WriterTest, DestructorWithoutCloseLeavesThePartialFileReadable) {
  {
    OmeTiffWriter w(path, layout);
    w.write(make_frame(layout, 2, 0));
    w.write(make_frame(layout, 0, 0));
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  const auto partial = dir.path() / "s.ome.tif.partial";
  ASSERT_TRUE(std::filesystem::exists(partial));
  // A plain TIFF of the planes in acquisition order.
  StackReader r(partial);
  EXPECT_EQ(r.info().kind, StackKind::Plain);
  EXPECT_EQ(r.info().size_z, 2);
  test::expect_pattern(r.read_plane(0, 0), 2, 0);
  test::expect_pattern(r.read_plane(0, 1), 0, 0);
}

TEST_F(WriterTest, CloseOnceAndNoWritesAfter) {
  OmeTiffWriter w(path, layout);
  w.write(make_frame(layout, 0, 0));
  w.close();
  EXPECT_THROW(w.close(), std::logic_error);
  EXPECT_THROW(w.write(make_frame(layout, 1, 0)), std::logic_error);
}

TEST_F(WriterTest, ReplacesAnOldPartialFile) {
  std::ofstream(dir.path() / "s.ome.tif.partial") << "left over from a crash";
  OmeTiffWriter w(path, layout);
  w.write(make_frame(layout, 0, 0));
  EXPECT_TRUE(w.close().path == path);
  EXPECT_NO_THROW(StackReader{path});
}

// A full disk, imitated with a file size limit: the failing write() reports a
// TiffError, later writes are refused, and close() still finalises the planes
// that were written before it.
TEST_F(WriterTest, AFailedWriteKeepsThePlanesBeforeIt) {
  struct FileSizeLimit {
    rlimit saved{};
    void (*old_handler)(int) = nullptr;
    explicit FileSizeLimit(rlim_t bytes) {
      getrlimit(RLIMIT_FSIZE, &saved);
      old_handler = std::signal(SIGXFSZ, SIG_IGN);  // EFBIG instead of a signal
      rlimit r = saved;
      r.rlim_cur = bytes;
      setrlimit(RLIMIT_FSIZE, &r);
    }
    ~FileSizeLimit() {
      setrlimit(RLIMIT_FSIZE, &saved);
      std::signal(SIGXFSZ, old_handler);
    }
  };
  const StackLayout L = make_layout(64, 64, PixelFormat::Mono16, 20, 1);  // 8 KiB a plane
  OmeTiffWriter w(path, L);
  int written = 0;
  {
    FileSizeLimit limit(40 * 1024);
    try {
      for (; written < 20; ++written) w.write(make_frame(L, written, 0));
      ADD_FAILURE() << "the size limit did not stop the writer";
    } catch (const TiffError& e) {
      EXPECT_THAT(e.what(), HasSubstr("cannot write"));
    }
    EXPECT_THROW(w.write(make_frame(L, 19, 0)), std::logic_error);
  }
  ASSERT_GT(written, 0);
  EXPECT_EQ(w.planes_written(), written);
  const ClosedStack closed = w.close();
  EXPECT_EQ(closed.size_z, written);
  StackReader r(path);
  ASSERT_EQ(r.info().size_z, written);
  for (int z = 0; z < written; ++z) test::expect_pattern(r.read_plane(0, z), z, 0);
}

TEST(BigTiffChoice, FollowsThePlannedSize) {
  StackLayout small = make_layout(512, 512, PixelFormat::Mono16, 140, 2);
  EXPECT_FALSE(needs_bigtiff(small, TiffCompression::None));
  StackLayout big = make_layout(2048, 2048, PixelFormat::Mono16, 300, 2);  // 5 GiB of pixels
  EXPECT_TRUE(needs_bigtiff(big, TiffCompression::None));
  // Just under 4 GiB of pixels: the metadata margin decides.
  StackLayout edge = make_layout(4096, 4096, PixelFormat::Mono16, 127, 1);  // 3.97 GiB
  EXPECT_TRUE(needs_bigtiff(edge, TiffCompression::None));
  StackLayout fits = make_layout(4096, 4096, PixelFormat::Mono16, 120, 1);  // 3.75 GiB
  EXPECT_FALSE(needs_bigtiff(fits, TiffCompression::None));
  EXPECT_TRUE(needs_bigtiff(fits, TiffCompression::Lzw));  // LZW may grow noisy data
  EXPECT_GT(estimated_file_bytes(small, TiffCompression::None), 140ull * 2 * 512 * 512 * 2);
}

TEST(BigTiffChoice, AutoOpensLargeStacksAsBigTiffAndNeverRefuses) {
  pinhole::test::TempDir dir;
  StackLayout big = make_layout(2048, 2048, PixelFormat::Mono16, 300, 2);
  OmeTiffWriter w(dir.path() / "big.ome.tif", big);
  EXPECT_TRUE(w.bigtiff());
  EXPECT_THAT([&] { OmeTiffWriter(dir.path() / "never.ome.tif", big, {TiffCompression::None, BigTiffMode::Never}); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("more than classic TIFF holds")));
}

// The BigTIFF switch follows the planned size; the threshold is a writer option so
// a stack of a few kilobytes takes the path a stack over 4 GiB takes.
TEST(BigTiffChoice, AStackPlannedAboveTheLimitIsBigTiffFromItsFirstByte) {
  pinhole::test::TempDir dir;
  const StackLayout L = make_layout(40, 30, PixelFormat::Mono16, 6, 2);
  const std::uint64_t planned = estimated_file_bytes(L, TiffCompression::None);
  OmeTiffWriterOptions at_limit;
  at_limit.classic_limit_bytes = planned;  // fits exactly: classic
  EXPECT_FALSE(writes_bigtiff(L, at_limit));
  EXPECT_FALSE(OmeTiffWriter(dir.path() / "classic.ome.tif", L, at_limit).bigtiff());
  OmeTiffWriterOptions options;
  options.classic_limit_bytes = planned - 1;
  EXPECT_TRUE(writes_bigtiff(L, options));

  const auto path = dir.path() / "big.ome.tif";
  OmeTiffWriter w(path, L, options);
  EXPECT_TRUE(w.bigtiff());
  for (const PlaneIndex& p : test::acquisition_order(6, 2, 2, true)) {
    drivers::Frame f = make_frame(L, p.z, p.c);
    f.meta.pass = p.z % 2;
    w.write(f);
    if (p.z == 0 && p.c == 0) {
      std::ifstream in(w.partial_path(), std::ios::binary);
      char head[4] = {};
      in.read(head, 4);
      EXPECT_EQ(head[2], 43) << "the crash-safe partial file is BigTIFF too";
    }
  }
  const ClosedStack closed = w.close();
  EXPECT_TRUE(closed.bigtiff);
  EXPECT_TRUE(closed.complete);

  StackReader r(path);
  const StackInfo& info = r.info();
  EXPECT_TRUE(info.bigtiff);
  EXPECT_EQ(info.kind, StackKind::Ome);
  EXPECT_EQ(info.size_z, 6);
  EXPECT_EQ(info.size_c, 2);
  EXPECT_DOUBLE_EQ(*info.voxel_um.x, 0.1946);
  EXPECT_DOUBLE_EQ(*info.voxel_um.z, 0.25);
  EXPECT_EQ(info.channel_names, (std::vector<std::string>{"green", "red"}));
  for (int c = 0; c < 2; ++c)
    for (int z = 0; z < 6; ++z) {
      EXPECT_EQ(r.read_plane(c, z).pixels, make_frame(L, z, c).pixels) << "z=" << z << " c=" << c;
      EXPECT_DOUBLE_EQ(*info.plane_position_z_um(c, z), make_frame(L, z, c).meta.z_readback_um);
    }
  // Never refuses only what classic TIFF really cannot hold, not what the test limit says.
  OmeTiffWriterOptions never = options;
  never.bigtiff = BigTiffMode::Never;
  EXPECT_FALSE(OmeTiffWriter(dir.path() / "never.ome.tif", L, never).bigtiff());
}

// What a reader that ignores OME-XML (ImageJ's plain TIFF reader) sees: IFDs in
// z order, channels interleaved, and the pixel size in the resolution tags.
class IfdOrder : public WriterTest, public testing::WithParamInterface<int> {};

// passes = 1: already in z order, finalised in place; 2: copied into z order.
TEST_P(IfdOrder, IfdsEndUpInZOrderWithResolutionInCentimetres) {
  OmeTiffWriter w(path, layout);
  for (const PlaneIndex& p : test::acquisition_order(layout.size_z, layout.size_c, GetParam(), true))
    w.write(make_frame(layout, p.z, p.c));
  w.close();

  TIFF* tif = TIFFOpen(path.c_str(), "r");
  ASSERT_NE(tif, nullptr);
  int k = 0;
  std::uint64_t last_data_offset = 0;
  do {
    // ImageJ streams through a stack: pixel data must lie at increasing offsets.
    EXPECT_GT(TIFFGetStrileOffset(tif, 0), last_data_offset) << "IFD " << k;
    last_data_offset = TIFFGetStrileOffset(tif, TIFFNumberOfStrips(tif) - 1);
    const int z = k / 2, c = k % 2;
    std::vector<std::uint16_t> row(layout.width);
    ASSERT_EQ(TIFFReadScanline(tif, row.data(), 0, 0), 1);
    EXPECT_EQ(row[5], test::pattern(5, 0, z, c, PixelFormat::Mono16)) << "IFD " << k;
    float xres = 0, yres = 0;
    std::uint16_t unit = 0;
    ASSERT_TRUE(TIFFGetField(tif, TIFFTAG_XRESOLUTION, &xres));
    ASSERT_TRUE(TIFFGetField(tif, TIFFTAG_YRESOLUTION, &yres));
    ASSERT_TRUE(TIFFGetField(tif, TIFFTAG_RESOLUTIONUNIT, &unit));
    EXPECT_EQ(unit, RESUNIT_CENTIMETER);
    EXPECT_NEAR(1e4 / xres, 0.1946, 1e-7);
    EXPECT_NEAR(1e4 / yres, 0.1946, 1e-7);
    char* desc = nullptr;
    EXPECT_EQ(TIFFGetField(tif, TIFFTAG_IMAGEDESCRIPTION, &desc) == 1, k == 0) << "only IFD 0 has the OME-XML";
    ++k;
  } while (TIFFReadDirectory(tif));
  TIFFClose(tif);
  EXPECT_EQ(k, 8);
}

INSTANTIATE_TEST_SUITE_P(Storage, IfdOrder, testing::Values(1, 2),
                         [](const auto& info) { return info.param == 1 ? "in_place" : "copied"; });

TEST_F(WriterTest, OmeXmlCarriesTheContract) {
  StackLayout L = layout;
  L.acquisition_date = "2024-05-01T12:00:00";
  L.description = "bead <15 µm> & friends";
  OmeTiffWriter w(path, L);
  for (const PlaneIndex& p : test::acquisition_order(L.size_z, L.size_c, 2, false)) w.write(make_frame(L, p.z, p.c));
  w.close();

  TIFF* tif = TIFFOpen(path.c_str(), "r");
  ASSERT_NE(tif, nullptr);
  char* desc = nullptr;
  ASSERT_TRUE(TIFFGetField(tif, TIFFTAG_IMAGEDESCRIPTION, &desc));
  const std::string xml = desc;
  TIFFClose(tif);

  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(xml.c_str()));
  const auto pixels = doc.child("OME").child("Image").child("Pixels");
  EXPECT_STREQ(doc.child("OME").child("Image").child("Description").text().get(), "bead <15 µm> & friends");
  EXPECT_STREQ(doc.child("OME").child("Image").child("AcquisitionDate").text().get(), "2024-05-01T12:00:00");
  EXPECT_STREQ(pixels.attribute("DimensionOrder").value(), "XYCZT");
  EXPECT_STREQ(pixels.attribute("Type").value(), "uint16");
  EXPECT_STREQ(pixels.attribute("PhysicalSizeX").value(), "0.1946");
  EXPECT_STREQ(pixels.attribute("PhysicalSizeXUnit").value(), "µm");
  EXPECT_STREQ(pixels.attribute("PhysicalSizeZ").value(), "0.25");
  EXPECT_STREQ(pixels.attribute("PhysicalSizeZUnit").value(), "µm");
  const auto ch = pixels.find_child_by_attribute("Channel", "Name", "red");
  EXPECT_STREQ(ch.attribute("Fluor").value(), "Texas Red");
  EXPECT_STREQ(ch.attribute("ExcitationWavelength").value(), "596");
  EXPECT_STREQ(ch.attribute("ExcitationWavelengthUnit").value(), "nm");
  EXPECT_STREQ(ch.attribute("EmissionWavelength").value(), "615");
  EXPECT_STREQ(ch.attribute("EmissionWavelengthUnit").value(), "nm");

  int tiffdata = 0, planes = 0;
  for (auto td : pixels.children("TiffData")) {
    // XYCZT: IFD = z * SizeC + c.
    EXPECT_EQ(td.attribute("IFD").as_int(), td.attribute("FirstZ").as_int() * 2 + td.attribute("FirstC").as_int());
    EXPECT_EQ(td.attribute("PlaneCount").as_int(), 1);
    ++tiffdata;
  }
  for (auto p : pixels.children("Plane")) {
    const int z = p.attribute("TheZ").as_int(), c = p.attribute("TheC").as_int();
    const auto expect = make_frame(L, z, c).meta;
    EXPECT_DOUBLE_EQ(p.attribute("PositionZ").as_double(), expect.z_readback_um);
    EXPECT_STREQ(p.attribute("PositionZUnit").value(), "µm");
    EXPECT_DOUBLE_EQ(p.attribute("DeltaT").as_double(), expect.scan_time_s);
    EXPECT_STREQ(p.attribute("DeltaTUnit").value(), "s");
    EXPECT_DOUBLE_EQ(p.attribute("ExposureTime").as_double(), expect.exposure_us);
    EXPECT_STREQ(p.attribute("ExposureTimeUnit").value(), "µs");
    EXPECT_STREQ(p.attribute("TheT").value(), "0");
    ++planes;
  }
  EXPECT_EQ(tiffdata, 8);
  EXPECT_EQ(planes, 8);
  // Schema order inside Pixels: Channel*, TiffData*, Plane*.
  std::string sequence;
  for (auto n : pixels.children()) sequence += n.name()[0];
  EXPECT_EQ(sequence, "CCTTTTTTTTPPPPPPPP");
}

}  // namespace
}  // namespace pinhole::acquisition

namespace pinhole::acquisition {
namespace {

// A full 512 x 512 8-bit plane is one 256 KiB strip. Reading the partial file
// with libtiff's default strip chopping used to split it into 8 KiB virtual
// strips, and the z-order copy then wrote 32 strips under RowsPerStrip = 512.
// The in-place path (planes already in z order) rewrites the first directory and
// had the same problem through "r+" mode.
void check_strips_of_full_size_planes(const std::vector<int>& order) {
  pinhole::test::TempDir dir;
  const auto path = dir.path() / "big.ome.tif";
  const StackLayout layout = test::make_layout(512, 512, drivers::PixelFormat::Mono8, 4, 1);
  OmeTiffWriter writer(path, layout);
  for (int z : order) writer.write(test::make_frame(layout, z, 0));
  writer.close();

  TIFF* tif = TIFFOpen(path.c_str(), "rc");  // no chopping: see the file as written
  ASSERT_NE(tif, nullptr);
  int planes = 0;
  do {
    std::uint32_t rows_per_strip = 0, height = 0;
    TIFFGetField(tif, TIFFTAG_ROWSPERSTRIP, &rows_per_strip);
    TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &height);
    const std::uint32_t expected = (height + rows_per_strip - 1) / rows_per_strip;
    EXPECT_EQ(TIFFNumberOfStrips(tif), expected) << "plane " << planes;
    ++planes;
  } while (TIFFReadDirectory(tif));
  TIFFClose(tif);
  EXPECT_EQ(planes, 4);
  StackReader reader(path);
  for (int z = 0; z < 4; ++z) EXPECT_EQ(reader.read_plane(0, z).pixels, test::make_frame(layout, z, 0).pixels);
}

TEST(WriterStrips, ZOrderCopyKeepsOneStripPerRowsPerStrip) { check_strips_of_full_size_planes({0, 2, 1, 3}); }
TEST(WriterStrips, InPlaceFinishKeepsOneStripPerRowsPerStrip) { check_strips_of_full_size_planes({0, 1, 2, 3}); }

}  // namespace
}  // namespace pinhole::acquisition
