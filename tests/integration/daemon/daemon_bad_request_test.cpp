// Requests pinholed must refuse, each with the right 4xx and a message, while it keeps serving.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "daemon_process.hpp"

namespace pinhole::test {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

class BadRequests : public ::testing::Test {
 protected:
  BadRequests() : daemon_(dir_.path() / "state"), client_(daemon_.client()) {}
  void TearDown() override {
    // Still serving after everything thrown at it.
    const auto health = client_.Get("/api/v1/health");
    ASSERT_TRUE(health);
    EXPECT_EQ(health->status, 200);
    if (expect_no_scans_) {
      EXPECT_EQ(json_of(client_.Get("/api/v1/scans"))["scans"].size(), 0u) << "a bad request queued a scan";
    }
  }
  json refused(const std::string& body, const std::string& type, int status = 400) {
    const auto r = client_.Post("/api/v1/scans", body, type);
    EXPECT_TRUE(r);
    if (!r) return {};
    EXPECT_EQ(r->status, status) << r->body;
    const json j = json::parse(r->body, nullptr, false);
    EXPECT_FALSE(j.is_discarded()) << r->body;
    EXPECT_TRUE(j.contains("error")) << r->body;
    return j;
  }

  bool expect_no_scans_ = true;
  TempDir dir_;
  DaemonProcess daemon_;
  httplib::Client client_;
};

TEST_F(BadRequests, MalformedJsonAndYamlGetTheirPosition) {
  const json j = refused("{\"name\": \"x\", \"stack\": {", "application/json");
  EXPECT_THAT(j["error"].get<std::string>(), HasSubstr("request body:"));
  EXPECT_THAT(j["error"].get<std::string>(), HasSubstr("invalid YAML"));
  EXPECT_GE(j["line"].get<int>(), 1);
  const json y = refused("name: x\nstack: [1, 2\nchannels: []\n", "application/yaml");
  EXPECT_THAT(y["error"].get<std::string>(), HasSubstr("request body:"));
  refused("", "application/yaml");
  refused("- just\n- a list\n", "application/yaml");
}

TEST_F(BadRequests, WrongTypesAndUnknownFieldsNameTheKey) {
  std::string plan = small_plan("typed");
  plan.replace(plan.find("slices: 20"), 10, "slices: many");
  const json wrong_type = refused(plan, "application/yaml");
  EXPECT_EQ(wrong_type["key"], "stack.slices");
  EXPECT_EQ(wrong_type["line"], 3);
  EXPECT_THAT(wrong_type["error"].get<std::string>(), HasSubstr("request body:3:"));
  const json unknown = refused(small_plan("extra") + "colour: red\n", "application/yaml");
  EXPECT_THAT(unknown["error"].get<std::string>(), HasSubstr("colour is not a known key"));
  const json json_unknown = refused(R"({"name": "j", "hardware": "../hardware/sim.yaml", "stack": {"start_um": 0,
      "step_um": 1, "slices": 3}, "chanels": []})", "application/json");
  EXPECT_THAT(json_unknown["error"].get<std::string>(), HasSubstr("chanels"));
  const json other_hardware = refused("name: x\nhardware: ../hardware/big-rig.yaml\n", "application/yaml");
  EXPECT_THAT(other_hardware["error"].get<std::string>(), HasSubstr("this daemon drives"));
  refused(small_plan("x"), "image/png", 415);
}

TEST_F(BadRequests, AHundredMegabyteBodyGets413) {
  const auto big = dir_.write("big.yaml", std::string(100 * 1024 * 1024, 'a'));
  const CommandResult r = run_command("curl -sS -o " + (dir_.path() / "out.json").string() +
                                      " -w '%{http_code}' -X POST -H 'Content-Type: application/yaml'"
                                      " --data-binary @" + big.string() + " " + daemon_.url() + "/api/v1/scans");
  EXPECT_EQ(r.out, "413") << r.err;
  EXPECT_THAT(read_text(dir_.path() / "out.json"), HasSubstr("request body larger than"));
}

TEST_F(BadRequests, UnknownAndPathLikeIds) {
  const auto unknown = client_.Get("/api/v1/scans/000099-nothing");
  EXPECT_EQ(unknown->status, 404);
  EXPECT_THAT(unknown->body, HasSubstr("no scan with id"));
  EXPECT_EQ(client_.Post("/api/v1/scans/000099-nothing/cancel", "", "application/json")->status, 404);
  for (const char* bad : {"/api/v1/scans/..%2F..%2Fetc%2Fpasswd/report", "/api/v1/scans/..", "/api/v1/scans/%2e%2e/stack",
                          "/api/v1/scans/000001-a.b/report", "/api/v1/scans/abc/events"}) {
    const auto r = client_.Get(bad);
    ASSERT_TRUE(r) << bad;
    EXPECT_EQ(r->status, 400) << bad << " " << r->body;
    EXPECT_THAT(r->body, HasSubstr("is not a scan id")) << bad;
  }
  // curl with --path-as-is sends the dots as they are.
  const CommandResult dots = run_command("curl -s --path-as-is -o /dev/null -w '%{http_code}' " + daemon_.url() +
                                         "/api/v1/scans/../../etc/passwd");
  EXPECT_THAT(dots.out, ::testing::AnyOf("400", "404"));
  EXPECT_EQ(client_.Get("/api/v1/nothing-here")->status, 404);
}

TEST_F(BadRequests, WrongMethodsGet405WithAllow) {
  const auto del = client_.Delete("/api/v1/scans");
  EXPECT_EQ(del->status, 405);
  EXPECT_EQ(del->get_header_value("Allow"), "GET, POST");
  const auto post_health = client_.Post("/api/v1/health", "", "application/json");
  EXPECT_EQ(post_health->status, 405);
  EXPECT_EQ(post_health->get_header_value("Allow"), "GET");
  EXPECT_EQ(client_.Get("/api/v1/scans/000001-x/cancel")->status, 405);
  EXPECT_EQ(client_.Put("/api/v1/scans/000001-x", "", "application/json")->status, 405);
}

TEST_F(BadRequests, ControlRequestsThatMeanNothingGet409) {
  expect_no_scans_ = false;
  const std::string id = submit(client_, small_plan("over"));
  wait_for_state(client_, id, "done");
  for (const char* action : {"cancel", "pause", "resume"}) {
    const auto r = client_.Post("/api/v1/scans/" + id + "/" + action, "", "application/json");
    EXPECT_EQ(r->status, 409) << action;
  }
  const auto stack_of_unknown = client_.Get("/api/v1/scans/000077-x/stack");
  EXPECT_EQ(stack_of_unknown->status, 404);
}

}  // namespace
}  // namespace pinhole::test
