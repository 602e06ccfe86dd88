#include "pinhole/acquisition/daemon/scan_id.hpp"

#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace pinhole::acquisition::daemon {
namespace {

TEST(ScanId, FoldsThePlanNameIntoASafeSlug) {
  EXPECT_EQ(make_scan_id(1, "bead-single-pass"), "000001-bead-single-pass");
  EXPECT_EQ(make_scan_id(42, "Bead Dual_Pass!!"), "000042-bead-dual-pass");
  EXPECT_EQ(make_scan_id(7, "..//"), "000007");
  EXPECT_LE(make_scan_id(3, std::string(200, 'a')).size(), 64u);
}

TEST(ScanId, MadeIdsAreValid) {
  const std::vector<std::string> names{"x", "bead", "A B C", "日本", "-lead-", std::string(100, 'z')};
  for (const std::string& name : names) {
    const std::string id = make_scan_id(12, name);
    EXPECT_TRUE(is_valid_scan_id(id)) << id;
    EXPECT_EQ(scan_id_sequence(id), 12);
  }
}

TEST(ScanId, RefusesPathLikeAndForeignText) {
  for (const char* bad : {"", "..", "../etc", "000001/../x", "000001-..", "000001-a/b", "000001-A", "12345",
                          "abcdef-x", "000001-", "000001x", "000001-a%2fb", "000001-a.b", "/000001"}) {
    EXPECT_FALSE(is_valid_scan_id(bad)) << bad;
  }
  EXPECT_FALSE(is_valid_scan_id(std::string("000001-a\0b", 10)));
  EXPECT_FALSE(is_valid_scan_id("000001-" + std::string(60, 'a')));
}

}  // namespace
}  // namespace pinhole::acquisition::daemon
