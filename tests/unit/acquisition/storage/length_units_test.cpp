#include <gtest/gtest.h>

#include "length_units.hpp"

namespace pinhole::acquisition::detail {
namespace {

TEST(LengthUnits, SpellingsOfMicrometre) {
  for (const char* u : {"\u00B5m", "\u03BCm", "um", "\\u00B5m", "micron", "Microns", " \u00B5m "})
    EXPECT_EQ(micrometres_per(u), 1.0) << u;
}

TEST(LengthUnits, OtherLengths) {
  EXPECT_EQ(micrometres_per("nm"), 1e-3);
  EXPECT_EQ(micrometres_per("mm"), 1e3);
  EXPECT_EQ(micrometres_per("cm"), 1e4);
  EXPECT_EQ(micrometres_per("m"), 1e6);
  EXPECT_EQ(micrometres_per("\u00C5"), 1e-4);
  EXPECT_EQ(micrometres_per("inch"), 25400.0);
  EXPECT_EQ(micrometres_per("Mm"), 1e12) << "megametre, not millimetre";
}

TEST(LengthUnits, NotPhysical) {
  for (const char* u : {"", "pixel", "reference frame", "furlong", "MM"}) EXPECT_FALSE(micrometres_per(u)) << u;
}

}  // namespace
}  // namespace pinhole::acquisition::detail
