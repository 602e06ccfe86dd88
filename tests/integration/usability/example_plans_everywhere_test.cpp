// Every example plan (config/scans/*.yaml) through `pinhole validate`,
// `pinhole scan --dry-run`, `pinhole scan` and pinholed: what validation
// accepts runs to completion in both, with the same numbers to the bit (the
// daemon opens its simulated instrument afresh for each scan, as the CLI does);
// each plan with a mistake the instrument cannot take (a laser line it lacks,
// z outside the stage's travel) is refused by all four with one message, at
// the same file:line:column.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <thread>

#include "daemon_process.hpp"
#include "quick_plan.hpp"

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

namespace pinhole::test {
namespace {

const fs::path kScans = kSource + "/config/scans";

std::vector<fs::path> example_plans() {
  std::vector<fs::path> plans;
  for (const auto& e : fs::directory_iterator(kScans))
    if (e.path().extension() == ".yaml") plans.push_back(e.path());
  std::sort(plans.begin(), plans.end());
  return plans;
}

// A useq-schema sequence keeps pinhole's own keys under metadata.pinhole.
bool is_useq(const YAML::Node& root) {
  return !root["stack"] && root["metadata"] && root["metadata"]["pinhole"];
}
YAML::Node pinhole_keys(YAML::Node root) {
  return is_useq(root) ? root["metadata"]["pinhole"] : root;
}

std::string hardware_of(const fs::path& plan) {
  const fs::path written =
      pinhole_keys(YAML::LoadFile(plan.string()))["hardware"].as<std::string>();
  return fs::canonical(written.is_absolute() ? written : kScans / written).string();
}

int lines_in(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

// The numbers a report gives: every object's, and a chondron plan's volumes;
// a time-lapse's, every track's at every point.
json numbers_of(const json& report) {
  if (report.contains("tracks")) {
    json out = json::array();
    for (const json& track : report["tracks"]) {
      for (const json& p : track["points"])
        out.push_back({track["id"], p["point"], p["state"], p.value("volume_um3", json()),
                       p.value("area_um2", json()), p.value("centroid_um", json())});
    }
    return out;
  }
  json out = {{"iso", report["settings"]["iso"]}, {"objects", json::array()}};
  for (const json& o : report["objects"]) {
    out["objects"].push_back({o["channel"], o["id"], o["volume_um3"], o["enclosed_volume_um3"],
                              o["area_um2"], o["centroid_um"], o["voxels"], o["iso"]});
  }
  if (report.contains("chondron")) {
    for (const json& c : report["chondron"]["chondrons"])
      out["chondrons"].push_back(
          {c["cell_volume_um3"], c["total_volume_um3"], c["pericellular_volume_um3"]});
  }
  return out;
}

// A copy of an example with its paths made absolute (it lives elsewhere) and `change` applied.
fs::path mutated_copy(const TempDir& dir, const fs::path& plan,
                      const std::function<void(YAML::Node&)>& change,
                      const std::string& suffix = "-mistaken") {
  YAML::Node root = YAML::LoadFile(plan.string());
  YAML::Node keys = pinhole_keys(root);
  const auto absolute = [&](YAML::Node node) {
    if (node && node.IsScalar() && fs::path(node.as<std::string>()).is_relative())
      node = fs::weakly_canonical(kScans / node.as<std::string>()).string();
  };
  absolute(keys["hardware"]);
  if (!keys["dyes"])
    keys["dyes"] = "../dyes.yaml";  // the default, which holds beside config/scans only
  absolute(keys["dyes"]);
  if (keys["simulation"]) absolute(keys["simulation"]["specimen"]);
  if (keys["chondron"] && keys["chondron"]["unmixing"])
    absolute(keys["chondron"]["unmixing"]["matrix"]);
  change(root);
  YAML::Emitter out;
  out << root;
  return dir.write(plan.stem().string() + suffix + ".yaml", std::string(out.c_str()) + "\n");
}

// The plan as this test runs it: a time-lapse shortened to its first two
// points, the fewest that follow a track from one point to the next (the
// whole series is time_lapse_example_tests', label slow).
fs::path as_run(const TempDir& dir, const fs::path& plan) {
  if (!YAML::LoadFile(plan.string())["time"]) return plan;
  return mutated_copy(
      dir, plan,
      [](YAML::Node& root) {
        const double interval = root["time"]["interval_s"].as<double>();
        root["time"] = YAML::Load("{interval_s: " + std::to_string(interval) + ", points: 2}");
      },
      "-first-points");
}

// One daemon per hardware profile the examples name, each scanning from config/scans.
class Daemons {
 public:
  explicit Daemons(const TempDir& dir) : dir_(dir) {}
  DaemonProcess& for_profile(const std::string& profile) {
    auto it = daemons_.find(profile);
    if (it == daemons_.end()) {
      const fs::path state = dir_.path() / ("state-" + std::to_string(daemons_.size()));
      it = daemons_
               .emplace(profile,
                        std::make_unique<DaemonProcess>(state, std::vector<std::string>{}, profile))
               .first;
    }
    return *it->second;
  }

 private:
  const TempDir& dir_;
  std::map<std::string, std::unique_ptr<DaemonProcess>> daemons_;
};

TEST(ExamplePlansEverywhere, AcceptedPlansRunInTheCliAndTheDaemonWithTheSameNumbers) {
  TempDir dir;
  Daemons daemons(dir);
  const fs::path cli_out = dir.path() / "cli";
  // Queued first, so the daemons scan while the CLI does.
  std::map<std::string, std::pair<std::string, std::string>>
      daemon_scans;  // scan name -> profile, id
  for (const fs::path& example : example_plans()) {
    SCOPED_TRACE(example.string());
    const fs::path plan = as_run(dir, example);
    const auto valid = pinhole("validate " + quote(plan));
    ASSERT_EQ(valid.exit_code, 0) << valid.err;
    EXPECT_THAT(valid.out, HasSubstr(plan.string() + ": valid "));
    const auto dry = pinhole("scan --dry-run " + quote(plan));
    ASSERT_EQ(dry.exit_code, 0) << dry.err;
    EXPECT_THAT(dry.out, HasSubstr("about "));

    const std::string profile = hardware_of(plan);
    httplib::Client client = daemons.for_profile(profile).client();
    const auto r = client.Post("/api/v1/scans", read_text(plan), "application/yaml");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 201) << r->body;
    const json body = json::parse(r->body);
    if (body.contains("id")) {
      daemon_scans[body["plan"].get<std::string>()] = {profile, body["id"]};
    } else {
      for (const json& s : body["series"]["scans"]) {
        const std::string id = s.get<std::string>();
        daemon_scans[id.substr(id.find('-') + 1)] = {profile, id};
      }
    }
  }
  std::set<std::string> cli_scans;
  for (const fs::path& example : example_plans()) {
    SCOPED_TRACE(example.string());
    const fs::path plan = as_run(dir, example);
    const auto scan = pinhole("scan -q " + quote(plan) + " --out " + quote(cli_out));
    EXPECT_EQ(scan.exit_code, 0) << scan.err;
    EXPECT_THAT(scan.out, Not(HasSubstr(": failed")));
  }
  for (const auto& e : fs::directory_iterator(cli_out)) {
    const std::string name = e.path().filename().string();
    if (name.size() > 12 && name.ends_with(".report.json"))
      cli_scans.insert(name.substr(0, name.size() - 12));
  }
  std::set<std::string> queued;
  for (const auto& [name, where] : daemon_scans) queued.insert(name);
  EXPECT_EQ(cli_scans, queued) << "every scan of every example, in both";

  for (const auto& [name, where] : daemon_scans) {
    SCOPED_TRACE(name);
    httplib::Client client = daemons.for_profile(where.first).client();
    const json status = wait_until(
        client, where.second,
        [](const json& s) { return s["state"] != "queued" && s["state"] != "running"; },
        std::chrono::seconds(600));
    ASSERT_EQ(status["state"], "done") << status.dump(2);
    const json daemon_report = json_of(client.Get("/api/v1/scans/" + where.second + "/report"));
    const json cli_report = json::parse(read_text(cli_out / (name + ".report.json")));
    EXPECT_EQ(cli_report["scan"]["state"], "completed");
    EXPECT_FALSE(cli_report[cli_report.contains("tracks") ? "tracks" : "objects"].empty());
    EXPECT_EQ(numbers_of(daemon_report), numbers_of(cli_report));
  }
}

// `key` as a regular expression; an entry of a list names it under scans[N].
void expect_refused_alike(const TempDir& dir, const fs::path& mistaken, const std::string& key,
                          const std::string& what, Daemons& daemons) {
  const std::regex placed(
      std::regex_replace(mistaken.string(), std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)") +
      R"(:[0-9]+:[0-9]+: (scans\[[0-9]+\]\.)?)" + key + " .*");
  std::string first;
  for (const std::string& command :
       std::vector<std::string>{"validate ", "scan --dry-run ",
                                "scan -q --out " + quote(dir.path() / "refused") + " "}) {
    SCOPED_TRACE(command);
    const auto r = pinhole(command + quote(mistaken));
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    EXPECT_EQ(lines_in(r.err), 1) << r.err;
    EXPECT_TRUE(std::regex_match(r.err.substr(0, r.err.size() - 1), placed)) << r.err;
    EXPECT_THAT(r.err, HasSubstr(what));
    if (first.empty()) first = r.err;
    EXPECT_EQ(r.err, first);
  }
  EXPECT_FALSE(fs::exists(dir.path() / "refused"));
  httplib::Client client = daemons.for_profile(hardware_of(mistaken)).client();
  const auto reply = client.Post("/api/v1/scans", read_text(mistaken), "application/yaml");
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->status, 400) << reply->body;
  const std::string message = json::parse(reply->body).value("error", "");
  const std::string after =
      first.substr(mistaken.string().size(), first.size() - mistaken.string().size() - 1);
  EXPECT_EQ(message, "request body" + after);
}

TEST(ExamplePlansEverywhere, EveryExampleWithAMistakeIsRefusedAlikeAtOnePlace) {
  TempDir dir;
  Daemons daemons(dir);
  for (const fs::path& plan : example_plans()) {
    SCOPED_TRACE(plan.string());
    const fs::path no_such_line = mutated_copy(dir, plan, [](YAML::Node& root) {
      // On no example instrument, below every band; a useq sequence's channels are its configs'.
      if (is_useq(root)) {
        const std::string config = root["channels"][0]["config"].as<std::string>();
        root["metadata"]["pinhole"]["channels"][config]["laser_line_nm"] = 445;
      } else {
        root["channels"][0]["laser_line_nm"] = 445;
      }
    });
    expect_refused_alike(dir, no_such_line, R"(channels\[0\]\.laser_line_nm)",
                         "445 nm is not a laser of", daemons);

    // A useq sequence's grid is made from its z_plan: the plan has no key of its own for it.
    const YAML::Node stack = YAML::LoadFile(plan.string())["stack"];
    if (!stack || (stack["relative_to"] && stack["relative_to"].as<std::string>() == "focus"))
      continue;
    const fs::path off_travel =
        mutated_copy(dir, plan, [](YAML::Node& root) { root["stack"]["start_um"] = 150.0; });
    expect_refused_alike(dir, off_travel, R"(stack\.start_um)", "outside the stage's travel",
                         daemons);
  }
}

}  // namespace
}  // namespace pinhole::test
