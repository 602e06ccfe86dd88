// Metadata that does not mislead: a point-scanning detector (the simulator's
// PMT) has no exposure time per frame, so every OME Plane's ExposureTime is
// its pixel dwell, not the camera default of 10 ms; a plan that gives such a
// detector an exposure_us is refused at that key.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tiffio.h>

#include <filesystem>
#include <regex>

#include "quick_plan.hpp"

using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

namespace pinhole::test {
namespace {

std::string ome_xml_of(const fs::path& stack) {
  TIFF* tif = TIFFOpen(stack.c_str(), "r");
  if (!tif) return "";
  char* description = nullptr;
  std::string xml =
      TIFFGetField(tif, TIFFTAG_IMAGEDESCRIPTION, &description) == 1 ? description : "";
  TIFFClose(tif);
  return xml;
}

TEST(OmeMetadataCli, APmtPlanesExposureTimeIsItsPixelDwell) {
  TempDir dir;
  const auto r =
      pinhole("scan -q " + quote(QuickPlan{}.write(dir)) + " --out " + quote(dir.path()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string xml = ome_xml_of(dir.path() / "quick.ome.tif");
  ASSERT_THAT(xml, HasSubstr("<Plane "));
  const std::regex exposure(R"re(ExposureTime="([^"]*)" ExposureTimeUnit="([^"]*)")re");
  int planes = 0;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), exposure);
       it != std::sregex_iterator(); ++it) {
    EXPECT_EQ((*it)[1].str(), "4");  // the plan's pixel_dwell_us
    EXPECT_EQ((*it)[2].str(), "\u00B5s");
    ++planes;
  }
  EXPECT_EQ(planes, 20);
  EXPECT_THAT(xml, Not(HasSubstr("ExposureTime=\"10000\"")));
}

TEST(OmeMetadataCli, AnExposureTimeForAPointScannerIsRefusedAtItsKey) {
  TempDir dir;
  QuickPlan p;
  p.channel =
      "{name: red, dye: Texas Red, laser_power_pct: 100, gain: 500, offset: 8, exposure_us: 5000}";
  const auto r = pinhole("validate " + quote(p.write(dir)));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr(":7:"));
  EXPECT_THAT(r.err, HasSubstr("channels[0].exposure_us"));
  EXPECT_THAT(r.err, HasSubstr("dwells"));
  EXPECT_THAT(r.err, HasSubstr("pixel_dwell_us"));
}

}  // namespace
}  // namespace pinhole::test
