// StackReader on TIFFs as other programs write them: plain pages, ImageJ and
// hand-written OME descriptions, tiles, compression, byte order, BigTIFF.

#include <gtest/gtest.h>

#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "storage_fixtures.hpp"
#include "temp_file.hpp"
#include "tiff_craft.hpp"

namespace pinhole::acquisition {
namespace {

using test::CraftPage;
using test::craft_stack;
using test::craft_tiff;

class ReaderFormats : public testing::Test {
 protected:
  pinhole::test::TempDir dir;
  std::filesystem::path path = dir.path() / "in.tif";

  void expect_all_planes(StackReader& r) {
    for (int c = 0; c < r.info().size_c; ++c)
      for (int z = 0; z < r.info().size_z; ++z) test::expect_pattern(r.read_plane(c, z), z, c);
  }
};

TEST_F(ReaderFormats, PlainStackHasNoVoxelSize) {
  craft_tiff(path, craft_stack(5));
  StackReader r(path);
  EXPECT_EQ(r.info().kind, StackKind::Plain);
  EXPECT_EQ(r.info().size_z, 5);
  EXPECT_EQ(r.info().size_c, 1);
  EXPECT_EQ(r.info().format, drivers::PixelFormat::Mono8);
  EXPECT_FALSE(r.info().voxel_um.x);
  EXPECT_FALSE(r.info().voxel_um.z);
  EXPECT_FALSE(r.info().voxel_um.complete());
  EXPECT_EQ(r.info().channel_names, std::vector<std::string>{""});
  EXPECT_FALSE(r.info().plane_position_z_um(0, 0));
  expect_all_planes(r);
}

TEST_F(ReaderFormats, PlainResolutionInCentimetresOrInches) {
  CraftPage page;
  page.resolution = 1e4f / 0.5f;
  page.resolution_unit = RESUNIT_CENTIMETER;
  craft_tiff(path, craft_stack(2, page));
  StackReader cm(path);
  ASSERT_TRUE(cm.info().voxel_um.x);
  EXPECT_NEAR(*cm.info().voxel_um.x, 0.5, 1e-6);
  EXPECT_FALSE(cm.info().voxel_um.z);

  page.resolution = 25400.0f / 2.0f;
  page.resolution_unit = RESUNIT_INCH;
  craft_tiff(path, craft_stack(2, page));
  StackReader inch(path);
  EXPECT_NEAR(*inch.info().voxel_um.y, 2.0, 1e-6);

  page.resolution = 4.0f;
  page.resolution_unit = RESUNIT_NONE;
  craft_tiff(path, craft_stack(2, page));
  EXPECT_FALSE(StackReader(path).info().voxel_um.x) << "unit none is not a physical size";
}

TEST_F(ReaderFormats, BigEndian16Bit) {
  CraftPage page;
  page.bits = 16;
  craft_tiff(path, craft_stack(3, page), "wb");
  StackReader r(path);
  EXPECT_EQ(r.info().format, drivers::PixelFormat::Mono16);
  expect_all_planes(r);
}

TEST_F(ReaderFormats, TiledAndCompressed) {
  for (std::uint16_t compression : {COMPRESSION_NONE, COMPRESSION_ADOBE_DEFLATE, COMPRESSION_LZW, COMPRESSION_PACKBITS}) {
    for (std::uint16_t bits : {8, 16}) {
      SCOPED_TRACE(testing::Message() << "compression " << compression << ", " << bits << " bits");
      CraftPage page;
      page.width = 37;  // not a multiple of the tile size
      page.height = 29;
      page.bits = bits;
      page.tiled = true;
      page.compression = compression;
      craft_tiff(path, craft_stack(3, page));
      StackReader tiled(path);
      expect_all_planes(tiled);

      page.tiled = false;
      craft_tiff(path, craft_stack(3, page));
      StackReader stripped(path);
      expect_all_planes(stripped);
    }
  }
}

TEST_F(ReaderFormats, BigTiff) {
  CraftPage page;
  page.bits = 16;
  craft_tiff(path, craft_stack(4, page), "w8");
  StackReader r(path);
  EXPECT_TRUE(r.info().bigtiff);
  expect_all_planes(r);
}

TEST_F(ReaderFormats, ImageJHyperstackWithChannelsAndCalibration) {
  std::vector<CraftPage> pages;
  for (int z = 0; z < 3; ++z)
    for (int c = 0; c < 2; ++c) {  // ImageJ order: channel fastest
      CraftPage p;
      p.bits = 16;
      p.z = z;
      p.c = c;
      p.resolution = 1.0f / 0.2f;
      pages.push_back(p);
    }
  pages[0].description = "ImageJ=1.53t\nimages=6\nchannels=2\nslices=3\nhyperstack=true\nunit=micron\nspacing=0.5\nloop=false\n";
  craft_tiff(path, pages);
  StackReader r(path);
  EXPECT_EQ(r.info().kind, StackKind::ImageJ);
  EXPECT_EQ(r.info().size_z, 3);
  EXPECT_EQ(r.info().size_c, 2);
  ASSERT_TRUE(r.info().voxel_um.complete());
  EXPECT_NEAR(*r.info().voxel_um.x, 0.2, 1e-6);
  EXPECT_NEAR(*r.info().voxel_um.z, 0.5, 1e-12);
  expect_all_planes(r);
}

TEST_F(ReaderFormats, ImageJUnitsAsToolsSpellThem) {
  const std::pair<std::string, double> units[] = {{"\\u00B5m", 1.0}, {"\u00B5m", 1.0}, {"um", 1.0}, {"nm", 1e-3}, {"mm", 1e3}};
  for (const auto& [unit, scale] : units) {
    SCOPED_TRACE(unit);
    CraftPage page;
    page.resolution = 4.0f;  // 0.25 units per pixel
    page.description = "ImageJ=1.53t\nimages=2\nslices=2\nunit=" + unit + "\nspacing=3\n";
    craft_tiff(path, craft_stack(2, page));
    StackReader r(path);
    ASSERT_TRUE(r.info().voxel_um.complete());
    EXPECT_NEAR(*r.info().voxel_um.x, 0.25 * scale, 1e-9 * scale);
    EXPECT_NEAR(*r.info().voxel_um.z, 3.0 * scale, 1e-9 * scale);
  }
  CraftPage page;
  page.resolution = 4.0f;
  page.description = "ImageJ=1.53t\nimages=2\nslices=2\nunit=pixel\n";
  craft_tiff(path, craft_stack(2, page));
  EXPECT_FALSE(StackReader(path).info().voxel_um.x);
}

TEST_F(ReaderFormats, ImageJWithoutSlicesKeyIsAZStack) {
  CraftPage page;
  page.description = "ImageJ=1.53t\nimages=4\n";
  craft_tiff(path, craft_stack(4, page));
  StackReader r(path);
  EXPECT_EQ(r.info().size_z, 4);
  expect_all_planes(r);
}

TEST_F(ReaderFormats, OmeWithOneTiffDataForAllPlanesAndOtherUnits) {
  // XYZCT: all of channel 0 first, then channel 1.
  std::vector<CraftPage> pages;
  for (int c = 0; c < 2; ++c)
    for (int z = 0; z < 3; ++z) {
      CraftPage p;
      p.z = z;
      p.c = c;
      pages.push_back(p);
    }
  pages[0].description = R"(<?xml version="1.0" encoding="UTF-8"?>
<OME xmlns="http://www.openmicroscopy.org/Schemas/OME/2016-06"><Image ID="Image:0"><Pixels ID="Pixels:0"
 DimensionOrder="XYZCT" Type="uint8" SizeX="16" SizeY="12" SizeZ="3" SizeC="2" SizeT="1"
 PhysicalSizeX="200" PhysicalSizeXUnit="nm" PhysicalSizeY="0.2" PhysicalSizeZ="0.001" PhysicalSizeZUnit="mm">
 <Channel ID="Channel:0:0" Name="A"/><Channel ID="Channel:0:1" Name="B"/>
 <TiffData PlaneCount="6"/>
 <Plane TheZ="1" TheC="0" TheT="0" PositionZ="0.002" PositionZUnit="mm"/>
 <Plane TheZ="2" TheC="0" TheT="0" PositionZ="5"/>
</Pixels></Image></OME>)";
  craft_tiff(path, pages);
  StackReader r(path);
  const StackInfo& info = r.info();
  EXPECT_EQ(info.kind, StackKind::Ome);
  EXPECT_EQ(info.size_z, 3);
  EXPECT_EQ(info.size_c, 2);
  EXPECT_EQ(info.channel_names, (std::vector<std::string>{"A", "B"}));
  ASSERT_TRUE(info.voxel_um.complete());
  EXPECT_NEAR(*info.voxel_um.x, 0.2, 1e-12);
  EXPECT_NEAR(*info.voxel_um.y, 0.2, 1e-12);  // PhysicalSizeYUnit defaults to µm
  EXPECT_NEAR(*info.voxel_um.z, 1.0, 1e-12);
  EXPECT_NEAR(info.plane_position_z_um(0, 1).value_or(-1), 2.0, 1e-12);
  EXPECT_FALSE(info.plane_position_z_um(0, 2)) << "PositionZ without unit is in the reference frame, not µm";
  EXPECT_FALSE(info.plane_position_z_um(1, 0));
  expect_all_planes(r);
}

TEST_F(ReaderFormats, OmeWithPrefixedElementsAndTiffDataOffsets) {
  std::vector<CraftPage> pages(4);
  pages[0].z = 1;  // IFD 0 holds z=1, IFD 1..3 hold z=0,2,3 (TiffData maps them)
  pages[1].z = 0;
  pages[2].z = 2;
  pages[3].z = 3;
  pages[0].description = R"(<?xml version="1.0"?>
<ome:OME xmlns:ome="http://www.openmicroscopy.org/Schemas/OME/2016-06"><ome:Image ID="Image:0"><ome:Pixels
 DimensionOrder="XYCZT" Type="uint8" SizeX="16" SizeY="12" SizeZ="4" SizeC="1" SizeT="1">
 <ome:TiffData IFD="1" FirstZ="0"/><ome:TiffData IFD="0" FirstZ="1"/><ome:TiffData IFD="2" FirstZ="2" PlaneCount="2"/>
</ome:Pixels></ome:Image></ome:OME>)";
  craft_tiff(path, pages);
  StackReader r(path);
  EXPECT_EQ(r.info().size_z, 4);
  EXPECT_FALSE(r.info().voxel_um.x);
  expect_all_planes(r);
}

}  // namespace
}  // namespace pinhole::acquisition
