#pragma once
// Whether a folder's filesystem can take a scan's files, checked before the
// scan starts so a full disk is a clear refusal rather than an abort mid-scan.

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace pinhole::acquisition {

// What a single scan needs room for (the message's parenthesis).
inline constexpr const char* kScanNeeds =
    "the stack, its z-ordered copy made at the end, and the report";

class InsufficientSpace : public std::runtime_error {
 public:
  InsufficientSpace(const std::filesystem::path& dir, std::uint64_t needed, std::uint64_t available,
                    const std::string& what = kScanNeeds);
  std::uint64_t needed() const { return needed_; }
  std::uint64_t available() const { return available_; }

 private:
  std::uint64_t needed_;
  std::uint64_t available_;
};

// Bytes an unprivileged process may still write in `dir` (statvfs f_bavail).
std::uint64_t available_bytes(const std::filesystem::path& dir);

// Throws InsufficientSpace when fewer than `needed` bytes are available.
// `what` says what the bytes are for.
void require_free_space(const std::filesystem::path& dir, std::uint64_t needed,
                        const std::string& what = kScanNeeds);

}  // namespace pinhole::acquisition
