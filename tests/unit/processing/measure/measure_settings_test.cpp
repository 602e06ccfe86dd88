#include "pinhole/processing/measure_settings.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace pinhole::processing {
namespace {

TEST(MeasureSettings, ModesRoundTripThroughTheirNames) {
  for (VertexMode m : {VertexMode::Exact, VertexMode::Midpoint}) {
    EXPECT_EQ(parse_vertex_mode(to_string(m)), m);
  }
  for (AmbiguityMode m :
       {AmbiguityMode::Asymptotic, AmbiguityMode::LargerVolume, AmbiguityMode::SmallerVolume}) {
    EXPECT_EQ(parse_ambiguity_mode(to_string(m)), m);
  }
  EXPECT_EQ(to_string(AmbiguityMode::LargerVolume), "larger-volume");
  EXPECT_EQ(to_string(VertexMode::Midpoint), "midpoint");
  EXPECT_FALSE(parse_vertex_mode("Exact"));
  EXPECT_FALSE(parse_ambiguity_mode("larger"));
  EXPECT_FALSE(parse_ambiguity_mode(""));
}

TEST(MeasureSettings, PrintsItself) {
  MeasureSettings s;
  EXPECT_EQ(to_string(s),
            "MeasureSettings{iso auto, vertices exact, ambiguity asymptotic, prefilter gaussian-3d "
            "(0.25, 0.25, 0.25) um, min_object 0 um3, axial_scale 1}");
  s.prefilter = Prefilter::None;
  EXPECT_NE(to_string(s).find("prefilter none"), std::string::npos);
  s.iso = 130;
  s.ambiguity = AmbiguityMode::SmallerVolume;
  std::ostringstream os;
  os << s;
  EXPECT_NE(os.str().find("iso 130"), std::string::npos);
  EXPECT_NE(os.str().find("smaller-volume"), std::string::npos);
}

}  // namespace
}  // namespace pinhole::processing
