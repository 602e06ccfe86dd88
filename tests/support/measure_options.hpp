#pragma once

// The `pinhole measure` options that repeat a report's prefilter and blur
// settings (its `settings` object), so a written stack is measured as it was
// live.
#include <string>

#include <nlohmann/json.hpp>

namespace pinhole::test {

inline std::string prefilter_and_blur_options(const nlohmann::json& settings) {
  std::string options = " --prefilter " + settings["prefilter"].get<std::string>();
  if (settings["prefilter"] == "gaussian-3d") {
    const auto& g = settings["gaussian_sigma_um"];
    options += " --gaussian-sigma-um " + g[0].dump() + "," + g[1].dump() + "," + g[2].dump();
  }
  if (!settings["blur_sigma_um"].is_null()) {
    const auto& b = settings["blur_sigma_um"];
    options += " --blur-sigma-um " + b[0].dump() + "," + b[1].dump() + "," + b[2].dump();
  } else {
    options += " --blur-sigma-um none";  // not the PSF of the stack's optics
  }
  return options;
}

}  // namespace pinhole::test
