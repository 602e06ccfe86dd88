// docs/plan-keys.md names every key the plan parser accepts: an unknown key
// put into each section is refused with the section's list of keys, and each
// of those must have its row in the reference.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "pinhole/acquisition/plan/scan_plan.hpp"
#include "pinhole/drivers/config_node.hpp"

using namespace pinhole;

namespace {

const std::string kSource = PINHOLE_SOURCE_DIR;
const std::string kPlan = kSource + "/config/scans/chondron-argon.yaml";

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The keys the parser lists when `section` (a path of map keys; "channels"
// means its first entry) gets a key it does not know.
std::set<std::string> keys_of(const std::vector<std::string>& section) {
  YAML::Node root = YAML::LoadFile(kPlan);
  YAML::Node node = root;
  for (const std::string& key : section) {
    YAML::Node next = key == "channels" ? node[key][0] : node[key];
    if (!next) next = YAML::Node(YAML::NodeType::Map);
    if (key != "channels") node[key] = next;
    node = next;
  }
  node["zz_not_a_key"] = 1;
  YAML::Emitter out;
  out << root;
  try {
    acquisition::parse_plan(drivers::ConfigNode::parse(out.c_str(), kPlan));
  } catch (const drivers::ConfigError& e) {
    const std::string what = e.what();
    std::smatch m;
    if (!std::regex_search(what, m, std::regex(R"(expected one of: ([^)]*)\))"))) {
      ADD_FAILURE() << "refused, but not with its keys: " << what;
      return {};
    }
    std::set<std::string> keys;
    std::stringstream list(m[1].str());
    for (std::string k; std::getline(list, k, ',');)
      keys.insert(k.substr(k.find_first_not_of(' ')));
    return keys;
  }
  ADD_FAILURE() << "an unknown key was accepted";
  return {};
}

TEST(PlanKeysDoc, EveryKeyTheParserAcceptsHasItsRow) {
  const std::string doc = read_text(kSource + "/docs/plan-keys.md");
  ASSERT_FALSE(doc.empty());
  const std::vector<std::vector<std::string>> sections = {
      {},
      {"simulation"},
      {"stack"},
      {"stack", "settle"},
      {"stack", "backlash"},
      {"detector"},
      {"detector", "roi"},
      {"channels"},
      {"channels", "averaging"},
      {"channels", "measure"},
      {"chondron"},
      {"chondron", "unmixing"},
      {"time"},
  };
  int checked = 0;
  for (const auto& section : sections) {
    std::string where;
    for (const auto& s : section) where += (where.empty() ? "" : ".") + s;
    const std::set<std::string> keys = keys_of(section);
    EXPECT_FALSE(keys.empty()) << (where.empty() ? "top level" : where);
    for (const std::string& key : keys) {
      ++checked;
      // A table row for it (x, y, width and height share the roi row).
      const bool row =
          doc.find("| `" + key + "` |") != std::string::npos ||
          (where == "detector.roi" && doc.find("`" + key + "` (px") != std::string::npos) ||
          (where == "chondron.unmixing" && doc.find("with `" + key + "`") != std::string::npos);
      EXPECT_TRUE(row) << "docs/plan-keys.md has no row for " << (where.empty() ? "" : where + ".")
                       << key;
    }
  }
  EXPECT_GT(checked, 50);
}

}  // namespace
