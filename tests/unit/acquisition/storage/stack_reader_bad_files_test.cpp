// Every bad file gives one TiffError naming the file and the problem; none crashes.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "pinhole/acquisition/storage/ome_tiff_writer.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/acquisition/storage/tiff_error.hpp"
#include "storage_fixtures.hpp"
#include "temp_file.hpp"
#include "tiff_craft.hpp"

namespace pinhole::acquisition {
namespace {

using test::CraftPage;
using test::craft_stack;
using test::craft_tiff;
using testing::AllOf;
using testing::HasSubstr;

class BadFiles : public testing::Test {
 protected:
  pinhole::test::TempDir dir;
  std::filesystem::path path = dir.path() / "bad.tif";

  void expect_open_error(const std::string& text) {
    EXPECT_THAT([&] { StackReader r(path); },
                testing::ThrowsMessage<TiffError>(AllOf(HasSubstr(path.string() + ": "), HasSubstr(text))));
  }

  std::string ome(const std::string& pixels_attrs, const std::string& inside) {
    return R"(<?xml version="1.0"?><OME xmlns="http://www.openmicroscopy.org/Schemas/OME/2016-06"><Image ID="Image:0"><Pixels )" +
           pixels_attrs + ">" + inside + "</Pixels></Image></OME>";
  }
  const std::string ok_attrs = R"(DimensionOrder="XYZCT" Type="uint8" SizeX="16" SizeY="12" SizeZ="3" SizeC="1" SizeT="1")";
};

TEST_F(BadFiles, MissingFile) { expect_open_error("no such file"); }

TEST_F(BadFiles, Folder) {
  path = dir.path();
  expect_open_error("not a regular file");
}

TEST_F(BadFiles, EmptyAndTinyFiles) {
  dir.write("bad.tif", "");
  expect_open_error("not a TIFF file (only 0 bytes)");
  dir.write("bad.tif", "II*");
  expect_open_error("only 3 bytes");
}

TEST_F(BadFiles, GarbageBytes) {
  std::string garbage(4096, '\0');
  std::mt19937 rng(7);
  for (char& ch : garbage) ch = static_cast<char>(rng());
  garbage[0] = 'G';
  dir.write("bad.tif", garbage);
  expect_open_error("not a TIFF file (starts with bytes 47");
}

TEST_F(BadFiles, TiffHeaderFollowedByGarbage) {
  std::string garbage(4096, '\0');
  std::mt19937 rng(11);
  for (char& ch : garbage) ch = static_cast<char>(rng());
  garbage.replace(0, 4, std::string("II*\0", 4));
  dir.write("bad.tif", garbage);
  EXPECT_THROW(StackReader{path}, TiffError);
}

// Cutting a pinhole stack anywhere gives a TiffError, or (if the cut spared
// everything needed) exactly the written data, never wrong pixels or a crash.
TEST_F(BadFiles, TruncatedAnywhere) {
  const StackLayout L = test::make_layout(24, 16, drivers::PixelFormat::Mono16, 6, 2);
  const auto full = dir.path() / "full.ome.tif";
  {
    OmeTiffWriter w(full, L);
    for (const PlaneIndex& p : test::acquisition_order(6, 2, 2, true)) w.write(test::make_frame(L, p.z, p.c));
    w.close();
  }
  std::ifstream in(full, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  int errors = 0;
  for (std::size_t cut = 4; cut < bytes.size(); cut += bytes.size() / 97 + 1) {
    SCOPED_TRACE(testing::Message() << "cut at " << cut << " of " << bytes.size());
    dir.write("bad.tif", bytes.substr(0, cut));
    try {
      StackReader r(path);
      for (int c = 0; c < r.info().size_c; ++c)
        for (int z = 0; z < r.info().size_z; ++z) test::expect_pattern(r.read_plane(c, z), z, c);
    } catch (const TiffError& e) {
      EXPECT_THAT(e.what(), HasSubstr(path.string()));
      ++errors;
    }
  }
  EXPECT_GT(errors, 90);
}

// A minimal classic little-endian TIFF, 8x8 8-bit, one strip after the IFD,
// so that cutting the file cuts pixel data and leaves the directory whole.
std::string minimal_tiff() {
  std::string t("II*\0", 4);
  const auto u16 = [&](unsigned v) { t += static_cast<char>(v & 0xff); t += static_cast<char>(v >> 8); };
  const auto u32 = [&](unsigned v) { u16(v & 0xffff); u16(v >> 16); };
  u32(8);
  const unsigned entries = 9, data_at = 8 + 2 + entries * 12 + 4;
  u16(entries);
  const auto entry = [&](unsigned tag, unsigned type, unsigned value) {
    u16(tag); u16(type); u32(1);
    if (type == 3) { u16(value); u16(0); } else { u32(value); }
  };
  entry(256, 3, 8); entry(257, 3, 8); entry(258, 3, 8); entry(259, 3, 1); entry(262, 3, 1);
  entry(273, 4, data_at); entry(277, 3, 1); entry(278, 3, 8); entry(279, 4, 64);
  u32(0);
  for (int i = 0; i < 64; ++i) t += static_cast<char>(i);
  return t;
}

TEST_F(BadFiles, TruncatedPixelDataIsNamedAtOpen) {
  const std::string whole = minimal_tiff();
  dir.write("bad.tif", whole);
  {
    StackReader r(path);
    EXPECT_EQ(r.read_plane(0, 0).pixels[63], 63);
  }
  dir.write("bad.tif", whole.substr(0, whole.size() - 20));
  expect_open_error("IFD 0: strip 0 ends at byte 186, past the end of the file (166 bytes): truncated?");
}

// Random byte damage anywhere: a TiffError or a stack of the right shape, never
// another exception or a crash (run under ASan+UBSan in CI).
TEST_F(BadFiles, RandomDamageOnlyEverGivesTiffError) {
  const StackLayout L = test::make_layout(24, 16, drivers::PixelFormat::Mono16, 6, 2);
  const auto full = dir.path() / "full.ome.tif";
  {
    OmeTiffWriter w(full, L, {TiffCompression::Deflate});
    for (const PlaneIndex& p : test::acquisition_order(6, 2, 2, true)) w.write(test::make_frame(L, p.z, p.c));
    w.close();
  }
  std::ifstream in(full, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::mt19937 rng(1);
  int errors = 0;
  for (int iter = 0; iter < 300; ++iter) {
    std::string damaged = bytes;
    for (int i = 0, n = 1 + static_cast<int>(rng() % 8); i < n; ++i)
      damaged[rng() % damaged.size()] = static_cast<char>(rng());
    dir.write("bad.tif", damaged);
    try {
      StackReader r(path);
      for (int c = 0; c < r.info().size_c; ++c)
        for (int z = 0; z < r.info().size_z; ++z) {
          const drivers::Frame f = r.read_plane(c, z);
          ASSERT_EQ(f.pixels.size(), f.expected_bytes());
        }
    } catch (const TiffError&) {
      ++errors;
    }
  }
  EXPECT_GT(errors, 100) << "most damage must be noticed";
}

TEST_F(BadFiles, OmeTiffDataPastTheLastIfd) {
  CraftPage page;
  page.description = ome(ok_attrs, R"(<TiffData IFD="0" PlaneCount="2"/><TiffData IFD="7" FirstZ="2"/>)");
  craft_tiff(path, craft_stack(3, page));
  expect_open_error("OME TiffData maps plane TheZ=2 TheC=0 to IFD 7, but the file has 3 IFDs");
}

TEST_F(BadFiles, OmeSizeZLargerThanTheFile) {
  CraftPage page;
  page.description = ome(R"(DimensionOrder="XYZCT" Type="uint8" SizeX="16" SizeY="12" SizeZ="5" SizeC="1" SizeT="1")", "");
  craft_tiff(path, craft_stack(3, page));
  expect_open_error("to IFD 3, but the file has 3 IFDs");
}

TEST_F(BadFiles, OmePlaneWithoutTiffData) {
  CraftPage page;
  page.description = ome(ok_attrs, R"(<TiffData IFD="0" PlaneCount="2"/>)");
  craft_tiff(path, craft_stack(3, page));
  expect_open_error("OME-XML maps no IFD to plane TheZ=2 TheC=0");
}

TEST_F(BadFiles, OmeTiffDataRunningPastTheImage) {
  CraftPage page;
  page.description = ome(ok_attrs, R"(<TiffData IFD="0" FirstZ="1" PlaneCount="3"/>)");
  craft_tiff(path, craft_stack(3, page));
  expect_open_error("TiffData IFD=0 PlaneCount=3 runs past the 3 planes of the image");
}

TEST_F(BadFiles, OmeNotWellFormed) {
  CraftPage page;
  page.description = "<?xml version=\"1.0\"?><OME><Image><Pixels SizeX=\"16\"></Image></OME>";
  craft_tiff(path, craft_stack(3, page));
  expect_open_error("OME-XML: not well-formed XML");
}

TEST_F(BadFiles, OmeBadAttributes) {
  const std::pair<std::string, std::string> cases[] = {
      {R"(DimensionOrder="XYZCT" Type="uint8" SizeX="16" SizeY="12" SizeZ="-3" SizeC="1" SizeT="1")",
       "Pixels SizeZ=\"-3\" is not an integer >= 1"},
      {R"(DimensionOrder="XYZCT" Type="uint8" SizeX="16" SizeY="12" SizeC="1" SizeT="1")", "Pixels has no SizeZ attribute"},
      {R"(DimensionOrder="XYQCT" Type="uint8" SizeX="16" SizeY="12" SizeZ="3" SizeC="1" SizeT="1")",
       "DimensionOrder \"XYQCT\""},
      {R"(DimensionOrder="XYZCT" Type="float" SizeX="16" SizeY="12" SizeZ="3" SizeC="1" SizeT="1")",
       "OME pixel Type \"float\" is not supported"},
      {R"(DimensionOrder="XYZCT" Type="uint8" SizeX="16" SizeY="12" SizeZ="1" SizeC="1" SizeT="3")",
       "OME SizeT=3: time series are not supported"},
      {R"(DimensionOrder="XYZCT" Type="uint8" SizeX="15" SizeY="12" SizeZ="3" SizeC="1" SizeT="1")",
       "OME SizeX/SizeY 15x12 differ from the TIFF's 16x12"},
      {R"(DimensionOrder="XYZCT" Type="uint8" SizeX="16" SizeY="12" SizeZ="3" SizeC="1" SizeT="1" PhysicalSizeX="wide")",
       "PhysicalSizeX=\"wide\" is not a number"},
  };
  for (const auto& [attrs, message] : cases) {
    SCOPED_TRACE(message);
    CraftPage page;
    page.description = ome(attrs, "");
    craft_tiff(path, craft_stack(3, page));
    expect_open_error(message);
  }
}

TEST_F(BadFiles, OmeReferringToAnotherFile) {
  CraftPage page;
  page.description = ome(ok_attrs, R"(<TiffData IFD="0" PlaneCount="3"><UUID FileName="other.ome.tif">urn:uuid:1</UUID></TiffData>)");
  craft_tiff(path, craft_stack(3, page));
  expect_open_error("multi-file OME-TIFF is not supported");
}

TEST_F(BadFiles, MixedPlaneSizes) {
  auto pages = craft_stack(3);
  pages[2].width = 8;
  craft_tiff(path, pages);
  expect_open_error("IFD 2: plane is 8x12 8-bit, but the stack's first plane (IFD 0) is 16x12 8-bit");
}

TEST_F(BadFiles, MixedBitDepths) {
  auto pages = craft_stack(2);
  pages[1].bits = 16;
  craft_tiff(path, pages);
  expect_open_error("IFD 1: plane is 16x12 16-bit");
}

TEST_F(BadFiles, UnsupportedSamples) {
  CraftPage page;
  page.bits = 32;
  page.sample_format = SAMPLEFORMAT_IEEEFP;
  craft_tiff(path, craft_stack(2, page));
  expect_open_error("IFD 0: 32-bit floating-point samples are not supported");

  page = {};
  page.samples = 3;
  page.photometric = PHOTOMETRIC_RGB;
  craft_tiff(path, craft_stack(2, page));
  expect_open_error("3 samples per pixel (RGB or multi-sample)");

  page = {};
  page.bits = 16;
  page.sample_format = SAMPLEFORMAT_INT;
  craft_tiff(path, craft_stack(2, page));
  expect_open_error("16-bit signed samples are not supported");

  page = {};
  page.photometric = PHOTOMETRIC_MINISWHITE;
  craft_tiff(path, craft_stack(2, page));
  expect_open_error("photometric interpretation min-is-white is not supported");
}

TEST_F(BadFiles, ImageJCountsThatDoNotAddUp) {
  CraftPage page;
  page.description = "ImageJ=1.53t\nimages=3\nchannels=2\nslices=2\n";
  craft_tiff(path, craft_stack(3, page));
  expect_open_error("channels=2 slices=2 frames=1 do not multiply to images=3");

  page.description = "ImageJ=1.53t\nimages=4\nslices=2\nframes=2\n";
  craft_tiff(path, craft_stack(4, page));
  expect_open_error("frames=2: time series are not supported");

  page.description = "ImageJ=1.53t\nimages=9\nslices=9\n";
  craft_tiff(path, craft_stack(3, page));
  expect_open_error("declares 9 images but the file has 3 IFDs");

  page.description = "ImageJ=1.53t\nimages=three\n";
  craft_tiff(path, craft_stack(3, page));
  expect_open_error("images=three is not an integer");
}

TEST_F(BadFiles, ReadPlaneOutOfRange) {
  craft_tiff(path, craft_stack(3));
  StackReader r(path);
  EXPECT_THROW(r.read_plane(0, 3), std::out_of_range);
  EXPECT_THROW(r.read_plane(1, 0), std::out_of_range);
  EXPECT_THROW(r.read_plane(0, -1), std::out_of_range);
}

TEST_F(BadFiles, CorruptCompressedDataFailsAtReadPlane) {
  CraftPage page;
  page.compression = COMPRESSION_ADOBE_DEFLATE;
  page.width = 64;
  page.height = 64;
  page.rows_per_strip = 64;
  craft_tiff(path, craft_stack(1, page));
  // Overwrite the middle of the deflate stream; the directory stays intact.
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(8 + 4);
  const std::string junk(32, '\xff');
  f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  f.close();
  StackReader r(path);
  EXPECT_THAT([&] { r.read_plane(0, 0); },
              testing::ThrowsMessage<TiffError>(HasSubstr("plane c=0 z=0 (IFD 0): cannot decode strip 0")));
}

}  // namespace
}  // namespace pinhole::acquisition
