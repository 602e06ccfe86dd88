// Which stack files the inputs of `pinhole measure` name (batch_measure.hpp).
#include <glob.h>

#include <algorithm>
#include <system_error>

#include "batch_measure.hpp"

namespace pinhole::cli {
namespace fs = std::filesystem;

namespace {

bool is_stack_name(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return ext == ".tif" || ext == ".tiff";
}

bool has_pattern(const std::string& s) {
  return s.find_first_of("*?[") != std::string::npos;
}

}  // namespace

std::vector<fs::path> stacks_of_input(const std::string& input) {
  std::error_code ec;
  std::vector<fs::path> out;
  if (fs::is_directory(input, ec)) {
    for (const auto& entry : fs::directory_iterator(input, ec)) {
      if (entry.is_regular_file(ec) && is_stack_name(entry.path())) out.push_back(entry.path());
    }
    std::sort(out.begin(), out.end());
    return out;
  }
  if (!fs::exists(input, ec) && has_pattern(input)) {
    glob_t found{};
    if (glob(input.c_str(), 0, nullptr, &found) == 0) {
      for (std::size_t i = 0; i < found.gl_pathc; ++i) {
        const fs::path p = found.gl_pathv[i];
        if (!fs::is_directory(p, ec)) out.push_back(p);
      }
    }
    globfree(&found);
    std::sort(out.begin(), out.end());
    return out;
  }
  return {fs::path(input)};
}

}  // namespace pinhole::cli
