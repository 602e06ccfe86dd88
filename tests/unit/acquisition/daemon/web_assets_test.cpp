// Which requests the live view's files answer without the token, and where
// pinholed looks for them.
#include "pinhole/acquisition/daemon/web_assets.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "temp_file.hpp"

namespace pinhole::acquisition::daemon {
namespace {

TEST(WebAssets, OnlyThePageAndItsAssetsGoWithoutTheToken) {
  EXPECT_TRUE(is_page_request("GET", "/"));
  EXPECT_TRUE(is_page_request("GET", "/assets/main.js"));
  EXPECT_TRUE(is_page_request("HEAD", "/assets/main.css"));
  EXPECT_TRUE(is_page_request("GET", "/?from=bookmark"));
  // The API however it is spelled, anything else, and every other method need it.
  for (const char* target :
       {"/api/v1/health", "/%61pi/v1/health", "//api/v1/health", "/api%2Fv1/health", "/assets/",
        "/assets/../api/v1/health", "/assets/%2E%2E%2Fapi", "/assets/a/b", "/index.html",
        "/metrics", "", "*"}) {
    EXPECT_FALSE(is_page_request("GET", target)) << target;
  }
  EXPECT_FALSE(is_page_request("POST", "/"));
  EXPECT_FALSE(is_page_request("DELETE", "/assets/main.js"));
}

TEST(WebAssets, AGivenWebDirNeedsItsIndex) {
  pinhole::test::TempDir dir;
  EXPECT_THROW(find_web_dir(dir.path().string(), "/nonexistent/bin/pinholed"), std::runtime_error);
  std::ofstream(dir.path() / "index.html") << "<!doctype html>";
  EXPECT_EQ(find_web_dir(dir.path().string(), "/nonexistent/bin/pinholed"),
            std::filesystem::absolute(dir.path()));
}

TEST(WebAssets, AnInstalledPageBesideTheExecutableIsFound) {
  pinhole::test::TempDir dir;
  std::filesystem::create_directories(dir.path() / "bin");
  std::filesystem::create_directories(dir.path() / "share/pinhole/web");
  std::ofstream(dir.path() / "bin/pinholed") << "";
  std::ofstream(dir.path() / "share/pinhole/web/index.html") << "<!doctype html>";
  const auto found = find_web_dir("", dir.path() / "bin/pinholed");
  ASSERT_TRUE(found);
  EXPECT_EQ(std::filesystem::canonical(*found),
            std::filesystem::canonical(dir.path() / "share/pinhole/web"));
}

}  // namespace
}  // namespace pinhole::acquisition::daemon
