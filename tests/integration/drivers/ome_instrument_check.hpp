#pragma once
// Test helper for the camera scan tests: what tifffile sees of a stack's OME
// Instrument (check_ome_instrument.py, which also writes a copy of the stack
// with tifffile), and `pinhole measure` of the stack and of that copy, with the
// settings the live measurement used.
// Needs PINHOLE_BIN, PINHOLE_SOURCE_DIR and DRIVERS_IT_DIR defined by the test target.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "measure_options.hpp"
#include "run_command.hpp"

namespace pinhole::test {

// Null when the checker failed (its stderr goes to the test output).
inline nlohmann::json ome_instrument_of(const std::filesystem::path& stack, const std::filesystem::path& rewrite) {
  const auto r = run_command("/usr/bin/python3 " + std::string(DRIVERS_IT_DIR) + "/check_ome_instrument.py " +
                             stack.string() + " --rewrite " + rewrite.string());
  if (r.exit_code != 0) {
    ADD_FAILURE() << "check_ome_instrument.py: " << r.err;
    return nullptr;
  }
  return nlohmann::json::parse(r.out);
}

// `pinhole measure --json` of `stack` with the live measurement's settings (from its report).
inline nlohmann::json measure_like_live(const std::string& pinhole, const std::filesystem::path& stack,
                                        const nlohmann::json& report) {
  const nlohmann::json& s = report["settings"];
  const std::string options = " --iso " + s["iso"].dump() + " --min-object-um3 " + s["min_object_um3"].dump() +
                              pinhole::test::prefilter_and_blur_options(s);
  const auto r = run_command(pinhole + " measure --json" + options + " " + stack.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.exit_code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json();
}

// The checks every camera scan's stack passes: valid (as far as the schema
// rules pinhole's parts touch go), one Detector the main image's channels link,
// and readable by pinhole's stack reader as written and as tifffile rewrote it,
// with the live numbers.
inline nlohmann::json expect_instrument_round_trip(const std::string& pinhole, const std::filesystem::path& stack,
                                                   const nlohmann::json& report,
                                                   const std::filesystem::path& work_dir) {
  const auto copy = work_dir / "rewritten-by-tifffile.ome.tif";
  nlohmann::json seen = ome_instrument_of(stack, copy);
  if (seen.is_null()) return seen;
  EXPECT_TRUE(seen["is_ome"]);
  EXPECT_TRUE(seen["problems"].empty()) << seen["problems"].dump(2);
  EXPECT_EQ(seen["detectors"].size(), 1u) << seen.dump(2);
  EXPECT_EQ(seen["images"][0]["instrument_ref"], "Instrument:0");
  for (const auto& ch : seen["images"][0]["channels"]) {
    EXPECT_EQ(ch["detector_settings"]["ID"], "Detector:0:0") << ch.dump();
  }
  EXPECT_TRUE(seen["rewrite"]["is_ome"]);
  EXPECT_TRUE(seen["rewrite"]["same_instrument"]) << "tifffile's copy reads back with another Instrument";
  const nlohmann::json live = report["objects"];
  for (const auto& file : {stack, copy}) {
    const nlohmann::json measured = measure_like_live(pinhole, file, report);
    if (measured.is_null()) continue;
    EXPECT_EQ(measured["objects"].size(), live.size()) << file;
    if (!live.empty() && !measured["objects"].empty()) {
      EXPECT_EQ(measured["objects"][0]["volume_um3"], live[0]["volume_um3"]) << file;
    }
  }
  return seen;
}

}  // namespace pinhole::test
