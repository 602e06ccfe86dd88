#include "pinhole/acquisition/daemon/bearer_token.hpp"

#include <sys/stat.h>

#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

namespace pinhole::acquisition::daemon {

std::string load_token_file(const std::filesystem::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw std::runtime_error(fmt::format("token file {}: cannot read it", path.string()));
  if ((st.st_mode & 077) != 0) {
    throw std::runtime_error(fmt::format("token file {}: readable by group or others (mode {:o}); chmod 600 it",
                                         path.string(), st.st_mode & 0777));
  }
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  const auto first = line.find_first_not_of(" \t\r\n");
  const auto last = line.find_last_not_of(" \t\r\n");
  if (first == std::string::npos) throw std::runtime_error(fmt::format("token file {}: is empty", path.string()));
  return line.substr(first, last - first + 1);
}

bool constant_time_equal(std::string_view a, std::string_view b) {
  // Always walks the expected length; a length mismatch still costs the same loop.
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  const std::size_t n = b.size();
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    diff |= static_cast<unsigned char>(x ^ static_cast<unsigned char>(b[i]));
  }
  return diff == 0;
}

bool bearer_matches(std::string_view header, std::string_view expected) {
  constexpr std::string_view kScheme = "Bearer ";
  if (header.size() < kScheme.size() || header.substr(0, kScheme.size()) != kScheme) return false;
  return constant_time_equal(header.substr(kScheme.size()), expected);
}

}  // namespace pinhole::acquisition::daemon
