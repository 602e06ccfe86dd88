#include "pinhole/acquisition/daemon/bearer_token.hpp"

#include <sys/stat.h>

#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "temp_file.hpp"

namespace pinhole::acquisition::daemon {
namespace {

TEST(BearerToken, ComparesWholeStrings) {
  EXPECT_TRUE(constant_time_equal("secret", "secret"));
  EXPECT_FALSE(constant_time_equal("secreT", "secret"));
  EXPECT_FALSE(constant_time_equal("secre", "secret"));
  EXPECT_FALSE(constant_time_equal("secrets", "secret"));
  EXPECT_FALSE(constant_time_equal("", "secret"));
  EXPECT_TRUE(constant_time_equal("", ""));
}

TEST(BearerToken, NeedsTheBearerScheme) {
  EXPECT_TRUE(bearer_matches("Bearer s3cr3t", "s3cr3t"));
  EXPECT_FALSE(bearer_matches("bearer s3cr3t", "s3cr3t"));
  EXPECT_FALSE(bearer_matches("Basic s3cr3t", "s3cr3t"));
  EXPECT_FALSE(bearer_matches("s3cr3t", "s3cr3t"));
  EXPECT_FALSE(bearer_matches("", "s3cr3t"));
  EXPECT_FALSE(bearer_matches("Bearer  s3cr3t", "s3cr3t"));
}

TEST(BearerToken, ReadsTheFirstLineOfAPrivateFile) {
  test::TempDir dir;
  const auto file = dir.write("token", "  abc123 \nignored\n");
  ::chmod(file.c_str(), 0600);
  EXPECT_EQ(load_token_file(file), "abc123");
}

TEST(BearerToken, RefusesFilesOthersCanRead) {
  test::TempDir dir;
  const auto file = dir.write("token", "abc123\n");
  ::chmod(file.c_str(), 0644);
  try {
    load_token_file(file);
    FAIL() << "a world-readable token file was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("chmod 600"));
  }
}

TEST(BearerToken, RefusesEmptyAndMissingFiles) {
  test::TempDir dir;
  const auto empty = dir.write("empty", "\n  \n");
  ::chmod(empty.c_str(), 0600);
  EXPECT_THROW(load_token_file(empty), std::runtime_error);
  EXPECT_THROW(load_token_file(dir.path() / "missing"), std::runtime_error);
}

}  // namespace
}  // namespace pinhole::acquisition::daemon
