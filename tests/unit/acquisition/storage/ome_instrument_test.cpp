// The OME Instrument of a stack: the devices its frames name (FrameMeta::detector,
// ::stage) become a Detector with per-channel DetectorSettings and a stage
// annotation, in the schema's element order, in finished and recovered stacks;
// readers that do not know them still read the stack.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <pugixml.hpp>
#include <tiffio.h>

#include <map>
#include <string>
#include <vector>

#include "ome_instrument.hpp"
#include "ome_xml.hpp"
#include "pinhole/acquisition/storage/ome_tiff_writer.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/acquisition/storage/stack_recovery.hpp"
#include "storage_fixtures.hpp"
#include "temp_file.hpp"

namespace pinhole::acquisition {
namespace {

using drivers::PixelFormat;
using test::make_frame;
using test::make_layout;
using testing::ElementsAre;
using testing::HasSubstr;

drivers::FrameDevice camera() {
  return {"aravis", "camera", {"Basler", "acA1920-40gm", "21234567", "4.2.1", "GigE Vision 192.168.1.20"}, ""};
}
drivers::FrameDevice apt_stage() {
  return {"thorlabs-apt", "focus", {"Thorlabs", "TDC001", "83000001", "2.1.3", "USB 001:002 (0403:faf0)"}, ""};
}

std::vector<std::string> element_names(pugi::xml_node node) {
  std::vector<std::string> names;
  for (auto c : node.children())
    if (c.type() == pugi::node_element) names.emplace_back(c.name());
  return names;
}

std::map<std::string, std::string> map_annotation(pugi::xml_node ome, const std::string& id) {
  std::map<std::string, std::string> out;
  for (auto m : ome.child("StructuredAnnotations").children("MapAnnotation")) {
    if (id != m.attribute("ID").value()) continue;
    EXPECT_STREQ(m.attribute("Namespace").value(), std::string(detail::kPinholeDeviceNamespace).c_str());
    for (auto kv : m.child("Value").children("M")) out[kv.attribute("K").value()] = kv.text().get();
  }
  return out;
}

std::string ome_xml_of(const std::filesystem::path& path) {
  TIFF* tif = TIFFOpen(path.c_str(), "r");
  if (!tif) return {};
  char* desc = nullptr;
  std::string xml = TIFFGetField(tif, TIFFTAG_IMAGEDESCRIPTION, &desc) ? desc : "";
  TIFFClose(tif);
  return xml;
}

detail::OmeDocument document_with_instrument() {
  detail::OmeDocument doc;
  doc.creator = "pinhole test";
  detail::OmeInstrument inst;
  detail::OmeDetector det;
  det.spec = {"Basler", "acA1920-40gm", "21234567"};
  det.annotation = {{"driver", "aravis"}, {"firmware", "4.2.1"}};
  inst.detectors.push_back(det);
  detail::OmeObjective obj;
  obj.spec = {"Nikon", "CFI Plan Apo Lambda 60x Oil", ""};
  obj.nominal_magnification = 60;
  obj.lens_na = 1.4;
  obj.immersion = "Oil";
  obj.correction = "PlanApo";
  inst.objectives.push_back(obj);
  inst.annotation = {{"stage.driver", "thorlabs-apt"}, {"stage.serial", "83000001"}};
  doc.instrument = inst;
  detail::OmeImage image;
  image.name = "bead";
  image.acquisition_date = "2026-12-13T10:00:00";
  image.size_x = 4;
  image.size_y = 2;
  image.size_z = 1;
  image.size_c = 2;
  image.pixel_type = "uint8";
  image.objective = 0;
  image.channels = {{"green", "CMFDA", 488.0, 517.0, detail::OmeDetectorSettings{0, 3.0, 10.0}},
                    {"red", "", std::nullopt, std::nullopt, std::nullopt}};
  image.planes = {{0, 0, 0, 1.0, 0.0, 100.0}, {0, 1, 1, 1.0, 0.1, 100.0}};
  doc.images.push_back(image);
  doc.annotations = {{"complete", "true"}};
  return doc;
}

}  // namespace

TEST(OmeInstrumentXml, ElementsAndReferencesFollowTheSchema) {
  const std::string xml = detail::to_ome_xml(document_with_instrument());
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(xml.c_str())) << xml;
  const auto ome = doc.child("OME");
  // OME: Instrument before Image before StructuredAnnotations.
  EXPECT_THAT(element_names(ome), ElementsAre("Instrument", "Image", "StructuredAnnotations"));
  const auto inst = ome.child("Instrument");
  EXPECT_STREQ(inst.attribute("ID").value(), "Instrument:0");
  EXPECT_THAT(element_names(inst), ElementsAre("Detector", "Objective", "AnnotationRef"));
  const auto det = inst.child("Detector");
  EXPECT_STREQ(det.attribute("ID").value(), "Detector:0:0");
  EXPECT_STREQ(det.attribute("Manufacturer").value(), "Basler");
  EXPECT_STREQ(det.attribute("Model").value(), "acA1920-40gm");
  EXPECT_STREQ(det.attribute("SerialNumber").value(), "21234567");
  EXPECT_FALSE(det.attribute("Type")) << "not known for a camera";
  EXPECT_STREQ(det.child("AnnotationRef").attribute("ID").value(), "Annotation:Detector:0:0");
  const auto obj = inst.child("Objective");
  EXPECT_STREQ(obj.attribute("ID").value(), "Objective:0:0");
  EXPECT_STREQ(obj.attribute("Immersion").value(), "Oil");
  EXPECT_STREQ(obj.attribute("Correction").value(), "PlanApo");
  EXPECT_STREQ(obj.attribute("LensNA").value(), "1.4");
  EXPECT_STREQ(obj.attribute("NominalMagnification").value(), "60");
  EXPECT_FALSE(obj.attribute("SerialNumber")) << "empty fields are left out";
  // Image: AcquisitionDate, InstrumentRef, ObjectiveSettings, Pixels, AnnotationRef.
  const auto image = ome.child("Image");
  EXPECT_THAT(element_names(image),
              ElementsAre("AcquisitionDate", "InstrumentRef", "ObjectiveSettings", "Pixels", "AnnotationRef"));
  EXPECT_STREQ(image.child("InstrumentRef").attribute("ID").value(), "Instrument:0");
  EXPECT_STREQ(image.child("ObjectiveSettings").attribute("ID").value(), "Objective:0:0");
  // Each channel links its DetectorSettings; a channel without any has none.
  const auto green = image.child("Pixels").find_child_by_attribute("Channel", "Name", "green");
  const auto settings = green.child("DetectorSettings");
  EXPECT_STREQ(settings.attribute("ID").value(), "Detector:0:0");
  EXPECT_STREQ(settings.attribute("Gain").value(), "3");
  EXPECT_STREQ(settings.attribute("Offset").value(), "10");
  EXPECT_FALSE(image.child("Pixels").find_child_by_attribute("Channel", "Name", "red").child("DetectorSettings"));
  // The annotations the devices refer to exist, in the device namespace.
  EXPECT_EQ(map_annotation(ome, "Annotation:Detector:0:0"),
            (std::map<std::string, std::string>{{"driver", "aravis"}, {"firmware", "4.2.1"}}));
  EXPECT_EQ(map_annotation(ome, "Annotation:Instrument:0").at("stage.serial"), "83000001");
  // pinhole's own reader still reads it, and keeps only its own annotation.
  const detail::ParsedOme parsed = detail::parse_ome_xml(xml, "s.ome.tif");
  EXPECT_EQ(parsed.size_c, 2);
  EXPECT_EQ(parsed.pinhole_annotations, (std::vector<std::pair<std::string, std::string>>{{"complete", "true"}}));
}

TEST(OmeInstrumentXml, NoInstrumentWithoutDevices) {
  detail::OmeDocument doc = document_with_instrument();
  doc.instrument = detail::OmeInstrument{};
  pugi::xml_document xml;
  ASSERT_TRUE(xml.load_string(detail::to_ome_xml(doc).c_str()));
  EXPECT_THAT(element_names(xml.child("OME")), ElementsAre("Image", "StructuredAnnotations"));
  EXPECT_FALSE(xml.child("OME").child("Image").child("InstrumentRef"));
  EXPECT_FALSE(xml.child("OME").child("Image").child("Pixels").child("Channel").child("DetectorSettings"));
}

class InstrumentOfFrames : public testing::Test {
 protected:
  pinhole::test::TempDir dir;
  std::filesystem::path path = dir.path() / "i.ome.tif";
  StackLayout layout = make_layout(8, 4, PixelFormat::Mono8, 3, 2);

  drivers::Frame frame(int z, int c) const {
    drivers::Frame f = make_frame(layout, z, c);
    f.meta.detector = camera();
    f.meta.stage = apt_stage();
    f.meta.gain = c == 0 ? 2.0 : 6.0;
    f.meta.offset = c == 0 ? 0.0 : 12.0;
    f.meta.objective = drivers::FrameObjective{"Nikon", "CFI Plan Apo Lambda 60X Oil", "", 60, 1.4, "Oil", "PlanApo"};
    return f;
  }
  void write_all(OmeTiffWriter& w) const {
    for (int z = 0; z < layout.size_z; ++z)
      for (int c = 0; c < layout.size_c; ++c) w.write(frame(z, c));
  }
  void expect_instrument(const std::string& xml) const {
    pugi::xml_document doc;
    ASSERT_TRUE(doc.load_string(xml.c_str())) << xml;
    const auto ome = doc.child("OME");
    const auto det = ome.child("Instrument").child("Detector");
    EXPECT_STREQ(det.attribute("Manufacturer").value(), "Basler");
    EXPECT_STREQ(det.attribute("Model").value(), "acA1920-40gm");
    EXPECT_STREQ(det.attribute("SerialNumber").value(), "21234567");
    EXPECT_FALSE(det.next_sibling("Detector")) << "one camera, one Detector";
    const auto detector_notes = map_annotation(ome, det.child("AnnotationRef").attribute("ID").value());
    EXPECT_EQ(detector_notes.at("driver"), "aravis");
    EXPECT_EQ(detector_notes.at("name"), "camera");
    EXPECT_EQ(detector_notes.at("firmware"), "4.2.1");
    EXPECT_EQ(detector_notes.at("connection"), "GigE Vision 192.168.1.20");
    const auto stage = map_annotation(ome, ome.child("Instrument").child("AnnotationRef").attribute("ID").value());
    EXPECT_EQ(stage.at("stage.driver"), "thorlabs-apt");
    EXPECT_EQ(stage.at("stage.model"), "TDC001");
    EXPECT_EQ(stage.at("stage.serial"), "83000001");
    const auto pixels = ome.child("Image").child("Pixels");
    std::vector<std::string> gains, offsets;
    for (auto ch : pixels.children("Channel")) {
      EXPECT_STREQ(ch.child("DetectorSettings").attribute("ID").value(), det.attribute("ID").value());
      gains.emplace_back(ch.child("DetectorSettings").attribute("Gain").value());
      offsets.emplace_back(ch.child("DetectorSettings").attribute("Offset").value());
    }
    EXPECT_THAT(gains, ElementsAre("2", "6"));
    EXPECT_THAT(offsets, ElementsAre("0", "12"));
    const auto objective = ome.child("Instrument").child("Objective");
    EXPECT_STREQ(objective.attribute("Manufacturer").value(), "Nikon");
    EXPECT_STREQ(objective.attribute("Model").value(), "CFI Plan Apo Lambda 60X Oil");
    EXPECT_STREQ(objective.attribute("NominalMagnification").value(), "60");
    EXPECT_STREQ(objective.attribute("LensNA").value(), "1.4");
    EXPECT_STREQ(objective.attribute("Immersion").value(), "Oil");
    EXPECT_STREQ(objective.attribute("Correction").value(), "PlanApo");
    EXPECT_STREQ(ome.child("Image").child("ObjectiveSettings").attribute("ID").value(), objective.attribute("ID").value());
  }
};

TEST_F(InstrumentOfFrames, AFinishedStackNamesItsDetectorAndStage) {
  OmeTiffWriter w(path, layout);
  write_all(w);
  w.close();
  expect_instrument(ome_xml_of(path));
  StackReader reader(path);  // the stack reader does not mind
  EXPECT_EQ(reader.info().size_z, 3);
  EXPECT_EQ(reader.info().size_c, 2);
  EXPECT_EQ(reader.read_plane(1, 2).pixels, make_frame(layout, 2, 1).pixels);
}

TEST_F(InstrumentOfFrames, ARecoveredStackHasTheSameInstrument) {
  {
    OmeTiffWriter w(path, layout);
    write_all(w);
  }  // no close(): a crash
  const RecoveredStack r = recover_partial_stack(dir.path() / "i.ome.tif.partial");
  EXPECT_EQ(r.planes_recovered, 6);
  expect_instrument(ome_xml_of(r.stack.path));
}

TEST_F(InstrumentOfFrames, FramesThatNameNoDeviceGiveNoInstrument) {
  OmeTiffWriter w(path, layout);
  for (int z = 0; z < layout.size_z; ++z)
    for (int c = 0; c < layout.size_c; ++c) w.write(make_frame(layout, z, c));
  w.close();
  const std::string xml = ome_xml_of(path);
  EXPECT_THAT(xml, testing::Not(HasSubstr("Instrument")));
  EXPECT_THAT(xml, testing::Not(HasSubstr("DetectorSettings")));
}

// The OME Detector Type is what the detector said of itself (FrameDevice::type),
// whatever its driver is called.
TEST(OmeInstrumentXml, TheDetectorTypeIsWhatTheDetectorDeclared) {
  for (const std::string type : {"PMT", "CMOS", ""}) {
    detail::PartialPlane plane;
    plane.meta.channel_index = 0;
    plane.meta.detector = camera();
    plane.meta.detector.driver = "some-driver";
    plane.meta.detector.type = type;
    plane.meta.stage = apt_stage();
    const detail::StackInstrument si = detail::instrument_of({plane}, 1);
    ASSERT_EQ(si.instrument.detectors.size(), 1u);
    EXPECT_EQ(si.instrument.detectors[0].type, type);
  }
}


}  // namespace pinhole::acquisition
