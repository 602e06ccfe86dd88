#pragma once
// Test helper: an example plan scanned once by the pinhole CLI for a whole
// test suite (a fixture's SetUpTestSuite makes one, TearDownTestSuite drops
// it), with its output directory, the command's result and the parsed
// report. The plan may first get keys added to its channel's `measure:` map;
// its relative paths then point into the source tree's config/.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "run_command.hpp"
#include "temp_file.hpp"

namespace pinhole::test {

class ScannedPlan {
 public:
  // config/scans/NAME.yaml of the source tree `source`, scanned by the
  // binary `pinhole`; `measure_keys` (e.g. "mesh: true") are added to the
  // measure map that ends with "blur_correction: psf}".
  static std::unique_ptr<ScannedPlan> scan(const std::string& pinhole, const std::string& source,
                                           const std::string& name,
                                           const std::string& measure_keys = "") {
    auto s = std::make_unique<ScannedPlan>();
    s->name = name;
    std::filesystem::path plan = source + "/config/scans/" + name + ".yaml";
    if (!measure_keys.empty()) {
      std::string text = read_text(plan);
      const std::string hardware = "hardware: ../hardware/sim.yaml";
      const std::string measure = "blur_correction: psf}";
      const std::size_t h = text.find(hardware), m = text.find(measure);
      if (h == std::string::npos || m == std::string::npos) {
        s->command.err =
            plan.string() + " has no '" + hardware + "' or no '" + measure + "' to edit";
        return s;
      }
      text.replace(m, measure.size(), "blur_correction: psf, " + measure_keys + "}");
      text.replace(h, hardware.size(),
                   "hardware: " + source + "/config/hardware/sim.yaml\ndyes: " + source +
                       "/config/dyes.yaml");
      s->plan_text = text;
      plan = s->dir.path() / (name + "-edited.yaml");
      std::ofstream(plan) << text;
    } else {
      s->plan_text = read_text(plan);
    }
    s->command =
        run_command(pinhole + " scan " + plan.string() + " -q --out " + s->dir.path().string());
    const auto report = s->dir.path() / (name + ".report.json");
    if (std::filesystem::exists(report)) s->report = nlohmann::json::parse(read_text(report));
    return s;
  }

  // Whether the scan ran and wrote its report; what it said otherwise.
  bool ok() const { return command.exit_code == 0 && report.has_value(); }
  std::string failure() const { return command.out + command.err; }
  std::filesystem::path stack() const { return dir.path() / (name + ".ome.tif"); }

  TempDir dir;
  std::string name;       // the plan's: NAME.ome.tif, NAME.report.json
  std::string plan_text;  // the plan as scanned
  CommandResult command;
  std::optional<nlohmann::json> report;
};

// A test suite's fixture over one scan, made before its first test:
// config/scans/<Suite::kPlan>.yaml with Suite::kMeasureKeys added ("" for
// none), by the binary PINHOLE_BIN of the source tree PINHOLE_SOURCE_DIR.
template <class Suite>
class ScannedPlanTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scanned_ =
        ScannedPlan::scan(PINHOLE_BIN, PINHOLE_SOURCE_DIR, Suite::kPlan, Suite::kMeasureKeys);
  }
  static void TearDownTestSuite() { scanned_.reset(); }
  void SetUp() override { ASSERT_TRUE(scanned_->ok()) << scanned_->failure(); }
  static std::filesystem::path dir() { return scanned_->dir.path(); }
  static const nlohmann::json& report() { return *scanned_->report; }
  static std::string stack() { return scanned_->stack().string(); }
  static inline std::unique_ptr<ScannedPlan> scanned_;
};

}  // namespace pinhole::test
