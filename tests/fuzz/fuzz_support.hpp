#pragma once
// Helpers shared by the libFuzzer targets: a private copy of the config tree
// (symlinks to the real dyes, specimens and profiles) where an input can be
// written as a file, for the parsers that take paths.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace pinhole::fuzz {

inline const std::filesystem::path& fuzz_root() {
  static const std::filesystem::path root = [] {
    namespace fs = std::filesystem;
    const fs::path config = std::string(PINHOLE_SOURCE_DIR) + "/config";
    const fs::path r = fs::temp_directory_path() / ("pinhole-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(r / "config" / "hardware");
    fs::create_directories(r / "config" / "scans");
    std::error_code ec;
    fs::create_symlink(config / "dyes.yaml", r / "config" / "dyes.yaml", ec);
    fs::create_symlink(config / "specimens", r / "config" / "specimens", ec);
    for (const auto& e : fs::directory_iterator(config / "hardware")) {
      fs::create_symlink(e.path(), r / "config" / "hardware" / e.path().filename(), ec);
    }
    return r;
  }();
  return root;
}

inline std::filesystem::path write_input(const std::filesystem::path& relative, const std::uint8_t* data, std::size_t size) {
  const auto path = fuzz_root() / relative;
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                static_cast<std::streamsize>(size));
  return path;
}

}  // namespace pinhole::fuzz
