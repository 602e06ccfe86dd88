#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ome_xml.hpp"

namespace pinhole::acquisition::detail {
namespace {

using testing::HasSubstr;

OmeDocument two_channel_doc() {
  OmeDocument doc;
  doc.creator = "pinhole test";
  OmeImage im;
  im.name = "a \"quoted\" <name> & more";
  im.size_x = 4;
  im.size_y = 3;
  im.size_z = 2;
  im.size_c = 2;
  im.pixel_type = "uint16";
  im.physical_x_um = 0.1946;
  im.physical_y_um = 0.2;
  im.physical_z_um = 0.5;
  im.channels = {{"green", "CMFDA", 492.0, 517.0}, {"red", "", std::nullopt, std::nullopt}};
  for (int z = 0; z < 2; ++z)
    for (int c = 0; c < 2; ++c) {
      OmePlane p;
      p.the_z = z;
      p.the_c = c;
      p.ifd = static_cast<std::uint32_t>(z * 2 + c);
      p.position_z_um = 3.0 + z;
      p.delta_t_s = z;
      im.planes.push_back(p);
    }
  doc.images.push_back(im);
  OmeImage extra = im;
  extra.name = "second";
  extra.size_z = 1;
  extra.size_c = 1;
  extra.planes = {OmePlane{0, 0, 4, 9.0, {}, {}}};
  extra.channels.resize(1);
  doc.images.push_back(extra);
  doc.annotations = {{"complete", "false"}, {"note", "x<y"}};
  return doc;
}

TEST(OmeXml, WrittenDocumentParsesBack) {
  const std::string xml = to_ome_xml(two_channel_doc());
  EXPECT_TRUE(looks_like_ome_xml(xml));
  EXPECT_THAT(xml, HasSubstr("Name=\"a &quot;quoted&quot; &lt;name> &amp; more\""));
  const ParsedOme p = parse_ome_xml(xml, "/some/dir/file.ome.tif");
  EXPECT_EQ(p.size_x, 4u);
  EXPECT_EQ(p.size_y, 3u);
  EXPECT_EQ(p.size_z, 2);
  EXPECT_EQ(p.size_c, 2);
  EXPECT_EQ(p.size_time, 1);
  EXPECT_EQ(p.pixel_type, "uint16");
  EXPECT_EQ(p.physical_x_um, 0.1946);
  EXPECT_EQ(p.physical_z_um, 0.5);
  EXPECT_EQ(p.channel_names, (std::vector<std::string>{"green", "red"}));
  // index c * size_z + z
  EXPECT_EQ(p.ifd_of_plane, (std::vector<std::optional<std::uint32_t>>{0, 2, 1, 3}));
  EXPECT_EQ(p.position_z_um, (std::vector<std::optional<double>>{3.0, 4.0, 3.0, 4.0}));
  EXPECT_EQ(p.pinhole_annotations,
            (std::vector<std::pair<std::string, std::string>>{{"complete", "false"}, {"note", "x<y"}}));
}

TEST(OmeXml, OptionalChannelAttributesAreLeftOut) {
  const std::string xml = to_ome_xml(two_channel_doc());
  EXPECT_THAT(xml, HasSubstr("Fluor=\"CMFDA\""));
  EXPECT_THAT(xml, testing::Not(HasSubstr("Fluor=\"\"")));
}

TEST(OmeXml, DimensionOrderDecidesThePlaneSequence) {
  const std::string xml = R"(<OME><Image><Pixels DimensionOrder="XYZCT" Type="uint8" SizeX="1" SizeY="1" SizeZ="3" SizeC="2" SizeT="1">
    <TiffData IFD="10" PlaneCount="6"/></Pixels></Image></OME>)";
  const ParsedOme p = parse_ome_xml(xml, "f.tif");
  EXPECT_EQ(p.ifd_of_plane, (std::vector<std::optional<std::uint32_t>>{10, 11, 12, 13, 14, 15}));
  const std::string czt = R"(<OME><Image><Pixels DimensionOrder="XYCZT" Type="uint8" SizeX="1" SizeY="1" SizeZ="3" SizeC="2" SizeT="1">
    <TiffData/></Pixels></Image></OME>)";
  const ParsedOme q = parse_ome_xml(czt, "f.tif");
  EXPECT_EQ(q.ifd_of_plane, (std::vector<std::optional<std::uint32_t>>{0, 2, 4, 1, 3, 5}));
}

TEST(OmeXml, TiffDataNamingThisFileIsFine) {
  const std::string xml = R"(<OME><Image><Pixels DimensionOrder="XYZCT" Type="uint8" SizeX="1" SizeY="1" SizeZ="1" SizeC="1" SizeT="1">
    <TiffData IFD="0"><UUID FileName="f.ome.tif">urn:uuid:x</UUID></TiffData></Pixels></Image></OME>)";
  EXPECT_NO_THROW(parse_ome_xml(xml, "/data/f.ome.tif"));
}

TEST(OmeXml, Errors) {
  EXPECT_THAT([] { parse_ome_xml("<NotOME/>", "f"); },
              testing::ThrowsMessage<std::runtime_error>(HasSubstr("root element is <NotOME>")));
  EXPECT_THAT([] { parse_ome_xml("<OME/>", "f"); }, testing::ThrowsMessage<std::runtime_error>(HasSubstr("no Image")));
  EXPECT_THAT([] { parse_ome_xml("<OME><Image/></OME>", "f"); },
              testing::ThrowsMessage<std::runtime_error>(HasSubstr("Image has no Pixels")));
  const std::string bad_plane = R"(<OME><Image><Pixels DimensionOrder="XYZCT" Type="uint8" SizeX="1" SizeY="1" SizeZ="2" SizeC="1" SizeT="1">
    <Plane TheZ="2" TheC="0" TheT="0"/></Pixels></Image></OME>)";
  EXPECT_THAT([&] { parse_ome_xml(bad_plane, "f"); },
              testing::ThrowsMessage<std::runtime_error>(HasSubstr("Plane TheZ=2 TheC=0 TheT=0 is outside SizeZ=2")));
}

}  // namespace
}  // namespace pinhole::acquisition::detail
