// The channel metadata OME-XML carries beyond names and planes: the
// measurement settings pinhole records per channel, and the optics (its own
// and what other writers put there), written and parsed back.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ome_xml.hpp"

namespace pinhole::acquisition::detail {
namespace {

using testing::HasSubstr;

OmeDocument doc_with_measurement(const KeyValues& green, const KeyValues& red) {
  OmeDocument doc;
  doc.creator = "pinhole test";
  OmeImage im;
  im.name = "two";
  im.size_x = 2;
  im.size_y = 2;
  im.size_z = 1;
  im.size_c = 2;
  im.pixel_type = "uint8";
  im.channels = {{"green", "CMFDA", 488.0, 517.0}, {"red", "", 561.0, 615.0}};
  im.channels[0].measurement = green;
  im.channels[1].measurement = red;
  for (int c = 0; c < 2; ++c)
    im.planes.push_back(OmePlane{0, c, static_cast<std::uint32_t>(c), 1.0, {}, {}});
  doc.images.push_back(im);
  doc.annotations = {{"complete", "true"}};
  return doc;
}

std::string pixels(const std::string& channels) {
  return R"(<Pixels DimensionOrder="XYZCT" Type="uint8" SizeX="1" SizeY="1" SizeZ="1" SizeC="2" SizeT="1">)" +
         channels + "</Pixels>";
}

TEST(OmeChannelMetadata, MeasurementSettingsRoundTripPerChannel) {
  const KeyValues green = {
      {"iso", "auto"}, {"blur_sigma_um", "0.1,0.1,0.3"}, {"note", "a<b & \"c\""}};
  const std::string xml = to_ome_xml(doc_with_measurement(green, {}));
  // Linked from its Channel, in the schema's place (after DetectorSettings), in its own namespace.
  EXPECT_THAT(xml, HasSubstr("<AnnotationRef ID=\"Annotation:Channel:0:0\" />\n      </Channel>"));
  EXPECT_THAT(xml, HasSubstr("<MapAnnotation ID=\"Annotation:Channel:0:0\" "
                             "Namespace=\"https://github.com/pinhole/ome/v1/measurement\">"));
  EXPECT_THAT(xml, testing::Not(HasSubstr("Annotation:Channel:0:1")));
  const ParsedOme p = parse_ome_xml(xml, "f.ome.tif");
  ASSERT_EQ(p.channel_measurement.size(), 2u);
  EXPECT_EQ(p.channel_measurement[0], green);
  EXPECT_EQ(p.channel_measurement[1], std::nullopt);
  // The stack's own annotation is still read as before, and is not taken for settings.
  EXPECT_EQ(p.pinhole_annotations, (KeyValues{{"complete", "true"}}));
}

TEST(OmeChannelMetadata, AnnotationsOfOtherNamespacesOrUnknownIdsAreNotSettings) {
  const std::string xml =
      "<OME><Image>" + pixels(R"(<Channel ID="Channel:0:0"><AnnotationRef ID="Annotation:x"/>
                                     <AnnotationRef ID="Annotation:missing"/></Channel><Channel ID="Channel:0:1"/>)") +
      R"(</Image><StructuredAnnotations><MapAnnotation ID="Annotation:x" Namespace="other">
                             <Value><M K="iso">1</M></Value></MapAnnotation></StructuredAnnotations></OME>)";
  const ParsedOme p = parse_ome_xml(xml, "f");
  EXPECT_EQ(p.channel_measurement,
            (std::vector<std::optional<KeyValues>>{std::nullopt, std::nullopt}));
}

TEST(OmeChannelMetadata, TwoSettingsAnnotationsOnOneChannelAreRefused) {
  const std::string ns = "https://github.com/pinhole/ome/v1/measurement";
  const std::string xml = "<OME><Image>" +
                          pixels(R"(<Channel ID="Channel:0:0"><AnnotationRef ID="Annotation:a"/>
                                     <AnnotationRef ID="Annotation:b"/></Channel>)") +
                          "</Image><StructuredAnnotations>"
                          "<MapAnnotation ID=\"Annotation:a\" Namespace=\"" +
                          ns +
                          "\"><Value/></MapAnnotation>"
                          "<MapAnnotation ID=\"Annotation:b\" Namespace=\"" +
                          ns +
                          "\"><Value/></MapAnnotation>"
                          "</StructuredAnnotations></OME>";
  EXPECT_THAT([&] { parse_ome_xml(xml, "f"); },
              testing::ThrowsMessage<std::runtime_error>(HasSubstr(
                  "Channel Channel:0:0 refers to more than one MapAnnotation of namespace " + ns)));
}

// What other OME writers state: the objective through ObjectiveSettings, its
// settings' index and medium, wavelengths and pinhole in units of their own.
TEST(OmeChannelMetadata, OpticsFromObjectiveSettingsAndChannels) {
  const std::string xml =
      R"(<OME><Instrument ID="Instrument:0">
      <Objective ID="Objective:0:0" LensNA="0.8" NominalMagnification="20"/>
      <Objective ID="Objective:0:1" LensNA="1.2" NominalMagnification="63" CalibratedMagnification="62.5" Immersion="Water"/>
    </Instrument><Image><InstrumentRef ID="Instrument:0"/>
      <ObjectiveSettings ID="Objective:0:1" RefractiveIndex="1.34" Medium="Glycerol"/>)" +
      pixels(R"(<Channel ID="Channel:0:0" EmissionWavelength="0.52" EmissionWavelengthUnit="µm"
                                     ExcitationWavelength="488" PinholeSize="60" AcquisitionMode="SpinningDiskConfocal"/>
                                    <Channel ID="Channel:0:1" EmissionWavelength="615" PinholeSize="0.05" PinholeSizeUnit="mm"/>)") +
      "</Image></OME>";
  const ParsedOme p = parse_ome_xml(xml, "f");
  ASSERT_EQ(p.channel_optics.size(), 2u);
  const ChannelOptics& g = p.channel_optics[0];
  EXPECT_EQ(g.lens_na, 1.2);
  EXPECT_EQ(g.magnification, 62.5);    // calibrated over nominal
  EXPECT_EQ(g.immersion, "Glycerol");  // the settings' medium over the objective's
  EXPECT_EQ(g.refractive_index, 1.34);
  EXPECT_DOUBLE_EQ(*g.emission_nm, 520.0);
  EXPECT_EQ(g.excitation_nm, 488.0);
  EXPECT_EQ(g.pinhole_diameter_um, 60.0);
  EXPECT_EQ(g.acquisition_mode, "SpinningDiskConfocal");
  EXPECT_TRUE(g.unreadable.empty());
  const ChannelOptics& r = p.channel_optics[1];
  EXPECT_EQ(r.lens_na, 1.2);
  EXPECT_EQ(r.emission_nm, 615.0);
  EXPECT_EQ(r.excitation_nm, std::nullopt);
  EXPECT_DOUBLE_EQ(*r.pinhole_diameter_um, 50.0);
  EXPECT_EQ(r.acquisition_mode, "");
}

TEST(OmeChannelMetadata, TheInstrumentsOnlyObjectiveWithoutObjectiveSettings) {
  const std::string with_one =
      R"(<OME><Instrument ID="Instrument:0"><Objective ID="Objective:0:0" LensNA="1.4" Immersion="Oil"/>
    </Instrument><Image><InstrumentRef ID="Instrument:0"/>)" +
      pixels("") + "</Image></OME>";
  EXPECT_EQ(parse_ome_xml(with_one, "f").channel_optics[0].lens_na, 1.4);
  EXPECT_EQ(parse_ome_xml(with_one, "f").channel_optics[1].immersion, "Oil");
  const std::string with_two =
      R"(<OME><Instrument ID="Instrument:0"><Objective ID="Objective:0:0" LensNA="1.4"/>
    <Objective ID="Objective:0:1" LensNA="0.5"/></Instrument><Image><InstrumentRef ID="Instrument:0"/>)" +
      pixels("") + "</Image></OME>";
  EXPECT_EQ(parse_ome_xml(with_two, "f").channel_optics[0].lens_na,
            std::nullopt);  // which one is not said
  const std::string no_ref =
      R"(<OME><Instrument ID="Instrument:0"><Objective ID="Objective:0:0" LensNA="1.4"/>
    </Instrument><Image>)" +
      pixels("") + "</Image></OME>";
  EXPECT_EQ(parse_ome_xml(no_ref, "f").channel_optics[0].lens_na, std::nullopt);
}

// Odd optics leave the stack readable: the value is left out and named.
TEST(OmeChannelMetadata, UnreadableOpticsAreNotedNotThrown) {
  const std::string xml =
      R"(<OME><Instrument ID="Instrument:0"><Objective ID="Objective:0:0" LensNA="1,4"/>
    </Instrument><Image><InstrumentRef ID="Instrument:0"/><ObjectiveSettings ID="Objective:0:0" RefractiveIndex="-1"/>)" +
      pixels(
          R"(<Channel ID="Channel:0:0" EmissionWavelength="615" EmissionWavelengthUnit="furlong"/>)") +
      "</Image></OME>";
  ParsedOme p;
  ASSERT_NO_THROW(p = parse_ome_xml(xml, "f"));
  const ChannelOptics& o = p.channel_optics[0];
  EXPECT_EQ(o.lens_na, std::nullopt);
  EXPECT_EQ(o.refractive_index, std::nullopt);
  EXPECT_EQ(o.emission_nm, std::nullopt);
  EXPECT_THAT(o.unreadable, testing::ElementsAre(
                                "Objective LensNA=\"1,4\" is not a positive number",
                                "ObjectiveSettings RefractiveIndex=\"-1\" is not a positive number",
                                "Channel EmissionWavelengthUnit=\"furlong\" is not a length unit"));
}

}  // namespace
}  // namespace pinhole::acquisition::detail
