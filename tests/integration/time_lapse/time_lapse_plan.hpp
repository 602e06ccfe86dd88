#pragma once
// A small time-lapse for quick tests: one chondrocyte of the osmotic specimen in an
// 88 x 88 ROI, measured in 66 slices, a stack every 20 s.

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace pinhole::test {

inline const std::string kSource = PINHOLE_SOURCE_DIR;
inline const std::string kPinhole = PINHOLE_BIN;
inline const std::string kPython = "/usr/bin/python3";
inline constexpr int kSlices = 66;
inline constexpr int kRoi = 88;

inline const std::string kMeasureAuto = "{iso: auto, min_object_um3: 10, blur_correction: psf}";

// `specimen` empty: config/specimens/chondrocytes-osmotic.yaml.
inline std::filesystem::path write_time_lapse_plan(const std::filesystem::path& dir,
                                                   const std::string& name, int points,
                                                   const std::string& specimen = "",
                                                   const std::string& measure = kMeasureAuto) {
  std::filesystem::create_directories(dir);
  const auto path = dir / (name + ".yaml");
  // chondrocyte-a at (44.0, 49.8, 8.2) um: pixels 226, 256; the ROI from (172, 208) holds it and
  // its drift.
  std::ofstream(path) << fmt::format(
      "name: {}\n"
      "hardware: {}/config/hardware/sim.yaml\n"
      "dyes: {}/config/dyes.yaml\n"
      "simulation: {{specimen: {}}}\n"
      "time: {{interval_s: 20, points: {}}}\n"
      "stack: {{start_um: 2.0, step_um: 0.19, slices: {}, settle: {{time_ms: 2}}}}\n"
      "detector: {{format: mono8, roi: {{x: 172, y: 208, width: {}, height: {}}}}}\n"
      "channels:\n"
      "  - {{name: green, dye: CMFDA, laser_power_pct: 100, gain: 500, offset: 8, pixel_dwell_us: "
      "1,\n"
      "     measure: {}}}\n",
      name, kSource, kSource,
      specimen.empty() ? kSource + "/config/specimens/chondrocytes-osmotic.yaml" : specimen, points,
      kSlices, kRoi, kRoi, measure);
  return path;
}

}  // namespace pinhole::test
