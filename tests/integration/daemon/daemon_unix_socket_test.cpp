// pinholed on `--listen unix:PATH`: the API, the event stream and the CLI
// clients over the socket; a stale socket from an earlier run is replaced.
#include <sys/socket.h>
#include <sys/stat.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "daemon_process.hpp"

namespace pinhole::test {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

httplib::Client unix_client(const std::filesystem::path& socket) {
  httplib::Client c(socket.string());
  c.set_address_family(AF_UNIX);
  c.set_read_timeout(30);
  return c;
}

TEST(DaemonUnixSocket, ServesTheApiEventsAndTheCliOverTheSocket) {
  TempDir dir;
  const auto socket = dir.path() / "pinholed.sock";
  const auto state = dir.path() / "state";
  std::string id;
  {
    DaemonProcess daemon(state, {"--listen", "unix:" + socket.string()});
    EXPECT_EQ(daemon.port(), 0);  // no TCP port
    struct stat st {};
    ASSERT_EQ(::stat(socket.c_str(), &st), 0);
    EXPECT_TRUE(S_ISSOCK(st.st_mode));

    auto client = unix_client(socket);
    EXPECT_EQ(json_of(client.Get("/api/v1/health"))["status"], "ok");
    id = submit(client, small_plan("sock", 10));
    EXPECT_EQ(id, "000001-sock");

    // The event stream over the socket, to the final state.
    std::vector<std::string> types;
    acquisition::daemon::DaemonClient events("unix:" + socket.string());
    const auto followed = events.follow_events("/api/v1/scans/" + id + "/events", [&](const std::string& type, const json& data) {
      types.push_back(type);
      return !(type == "state" && data["state"] == "done");
    });
    ASSERT_FALSE(types.empty());
    EXPECT_EQ(types.front(), "state");
    EXPECT_EQ(types.back(), "state");
    EXPECT_EQ(std::count(types.begin(), types.end(), "slice"), 10);
    EXPECT_EQ(json_of(client.Get("/api/v1/scans/" + id))["state"], "done");
    EXPECT_EQ(json_of(client.Get("/api/v1/scans/" + id + "/report"))["scan"]["state"], "completed");
    const auto stack = client.Get("/api/v1/scans/" + id + "/stack");
    ASSERT_TRUE(stack);
    EXPECT_EQ(stack->status, 200);
    EXPECT_EQ(stack->body, read_text(state / "scans" / id / "sock.ome.tif"));

    // The CLI clients with --daemon unix:PATH.
    const std::string at = " --daemon unix:" + socket.string();
    const auto plan = dir.write("again.yaml", small_plan("again", 10));
    const CommandResult submitted = run_command(std::string(PINHOLE_BIN) + " submit --wait -q" + at + " " + plan.string());
    EXPECT_EQ(submitted.exit_code, 0) << submitted.err;
    EXPECT_THAT(submitted.out, HasSubstr("000002-again"));
    const CommandResult status = run_command(std::string(PINHOLE_BIN) + " status" + at);
    EXPECT_EQ(status.exit_code, 0) << status.err;
    EXPECT_THAT(status.out, HasSubstr("000001-sock"));
    EXPECT_THAT(status.out, HasSubstr("000002-again"));
    EXPECT_EQ(daemon.stop(SIGTERM), 0) << daemon.log();
  }
  // The socket file is left behind by a kill -9; the next start replaces it.
  {
    DaemonProcess daemon(state, {"--listen", "unix:" + socket.string()});
    auto client = unix_client(socket);
    EXPECT_EQ(json_of(client.Get("/api/v1/scans/" + id))["state"], "done");
    daemon.stop(SIGKILL);
  }
  ASSERT_TRUE(std::filesystem::exists(socket));
  DaemonProcess after_kill(state, {"--listen", "unix:" + socket.string()});
  auto client = unix_client(socket);
  EXPECT_EQ(json_of(client.Get("/api/v1/health"))["status"], "ok");
  EXPECT_EQ(json_of(client.Get("/api/v1/scans"))["total"], 2);
}

TEST(DaemonUnixSocket, AUnixSocketNeedsNoTokenButHonoursOne) {
  TempDir dir;
  const auto socket = dir.path() / "t.sock";
  const auto token = dir.write("token", "sock-token-0123456789\n");
  std::filesystem::permissions(token, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  DaemonProcess daemon(dir.path() / "state", {"--listen", "unix:" + socket.string(), "--token-file", token.string()});
  auto client = unix_client(socket);
  EXPECT_EQ(client.Get("/api/v1/health")->status, 401);
  EXPECT_EQ(client.Get("/api/v1/health", {{"Authorization", "Bearer sock-token-0123456789"}})->status, 200);
}

}  // namespace
}  // namespace pinhole::test
