#pragma once
// The one exception type storage throws for a file it cannot write or read.

#include <filesystem>
#include <stdexcept>
#include <string>

namespace pinhole::acquisition {

// what() is "PATH: PROBLEM" so a CLI can print it as it is.
class TiffError : public std::runtime_error {
 public:
  TiffError(const std::filesystem::path& path, const std::string& problem);

  const std::filesystem::path& path() const noexcept { return path_; }
  const std::string& problem() const noexcept { return problem_; }

 private:
  std::filesystem::path path_;
  std::string problem_;
};

}  // namespace pinhole::acquisition
