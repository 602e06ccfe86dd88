// Token auth on loopback, and the refusal to listen beyond loopback without a token.
#include <sys/stat.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "daemon_process.hpp"

namespace pinhole::test {
namespace {

using ::testing::HasSubstr;

TEST(DaemonSecurity, WithATokenFileEveryRequestNeedsTheToken) {
  TempDir dir;
  const auto token = dir.write("token", "correct-horse-battery-staple\n");
  ::chmod(token.c_str(), 0600);
  DaemonProcess daemon(dir.path() / "state", {"--token-file", token.string()});
  auto client = daemon.client();
  for (const char* path : {"/api/v1/health", "/api/v1/scans", "/api/v1/metrics", "/api/v1/scans/000001-x/events"}) {
    const auto none = client.Get(path);
    ASSERT_TRUE(none);
    EXPECT_EQ(none->status, 401) << path;
    EXPECT_EQ(none->get_header_value("WWW-Authenticate"), "Bearer realm=\"pinholed\"");
    const auto wrong = client.Get(path, {{"Authorization", "Bearer correct-horse-battery-stapl"}});
    EXPECT_EQ(wrong->status, 401) << path;
    EXPECT_THAT(wrong->body, HasSubstr("wrong token"));
  }
  const auto post = client.Post("/api/v1/scans", small_plan("nope"), "application/yaml");
  EXPECT_EQ(post->status, 401);
  const auto right = client.Get("/api/v1/health", {{"Authorization", "Bearer correct-horse-battery-staple"}});
  EXPECT_EQ(right->status, 200);
  const auto scans = client.Get("/api/v1/scans", {{"Authorization", "Bearer correct-horse-battery-staple"}});
  EXPECT_EQ(json_of(scans)["scans"].size(), 0u);  // the refused POST queued nothing

  // The CLI passes the token from --token-file.
  const CommandResult status = run_command(std::string(PINHOLE_BIN) + " status --daemon " + daemon.url() +
                                           " --token-file " + token.string());
  EXPECT_EQ(status.exit_code, 0) << status.err;
  const CommandResult refused = run_command(std::string(PINHOLE_BIN) + " status --daemon " + daemon.url());
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_THAT(refused.err, HasSubstr("needs Authorization"));
}

TEST(DaemonSecurity, ANonLoopbackListenWithoutATokenIsRefusedBeforeBinding) {
  TempDir dir;
  const CommandResult r = run_command(std::string(PINHOLED_BIN) + " --hardware " + kSimProfile +
                                      " --listen 0.0.0.0:0 --state-dir " + (dir.path() / "state").string() +
                                      " --port-file " + (dir.path() / "port").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("refusing to listen on 0.0.0.0:0 without --token-file"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "port"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "state")) << "it started up before refusing";
}

TEST(DaemonSecurity, AWorldReadableTokenFileIsRefused) {
  TempDir dir;
  const auto token = dir.write("token", "secret\n");
  ::chmod(token.c_str(), 0644);
  const CommandResult r = run_command(std::string(PINHOLED_BIN) + " --hardware " + kSimProfile +
                                      " --listen 127.0.0.1:0 --token-file " + token.string() + " --state-dir " +
                                      (dir.path() / "state").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("chmod 600"));
}

}  // namespace
}  // namespace pinhole::test
