#include "pinhole/acquisition/storage/free_space.hpp"

#include <fmt/format.h>
#include <sys/statvfs.h>

#include <cerrno>
#include <system_error>

namespace pinhole::acquisition {

namespace {
std::string mib(std::uint64_t bytes) {
  return fmt::format("{:.1f} MiB", static_cast<double>(bytes) / (1 << 20));
}
}  // namespace

InsufficientSpace::InsufficientSpace(const std::filesystem::path& dir, std::uint64_t needed,
                                     std::uint64_t available, const std::string& what)
    : std::runtime_error(
          fmt::format("{}: not enough free space for this scan: it needs {} ({}), {} are free",
                      dir.string(), mib(needed), what, mib(available))),
      needed_(needed),
      available_(available) {}

std::uint64_t available_bytes(const std::filesystem::path& dir) {
  struct statvfs s {};
  if (::statvfs(dir.c_str(), &s) != 0) {
    throw std::system_error(errno, std::generic_category(),
                            fmt::format("{}: cannot ask for free space", dir.string()));
  }
  return static_cast<std::uint64_t>(s.f_bavail) * s.f_frsize;
}

void require_free_space(const std::filesystem::path& dir, std::uint64_t needed,
                        const std::string& what) {
  const std::uint64_t available = available_bytes(dir);
  if (available < needed) throw InsufficientSpace(dir, needed, available, what);
}

}  // namespace pinhole::acquisition
