#include "pinhole/acquisition/daemon/scan_id.hpp"

#include <fmt/format.h>

namespace pinhole::acquisition::daemon {

namespace {
constexpr std::size_t kDigits = 6;
constexpr std::size_t kMaxLength = 64;

bool is_slug_char(char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-'; }
}  // namespace

std::string make_scan_id(int sequence, std::string_view plan_name) {
  std::string id = fmt::format("{:0{}d}", sequence, kDigits);
  std::string slug;
  for (char c : plan_name) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    const char folded = is_slug_char(c) ? c : '-';
    if (folded == '-' && (slug.empty() || slug.back() == '-')) continue;  // no runs of '-'
    slug += folded;
  }
  while (!slug.empty() && slug.back() == '-') slug.pop_back();
  if (!slug.empty()) id += "-" + slug;
  if (id.size() > kMaxLength) id.resize(kMaxLength);
  while (id.back() == '-') id.pop_back();
  return id;
}

bool is_valid_scan_id(std::string_view id) {
  if (id.size() < kDigits || id.size() > kMaxLength) return false;
  for (std::size_t i = 0; i < kDigits; ++i) {
    if (id[i] < '0' || id[i] > '9') return false;
  }
  if (id.size() == kDigits) return true;
  if (id[kDigits] != '-' || id.size() == kDigits + 1 || id.back() == '-') return false;
  for (std::size_t i = kDigits + 1; i < id.size(); ++i) {
    if (!is_slug_char(id[i])) return false;
  }
  return true;
}

int scan_id_sequence(std::string_view id) {
  int n = 0;
  for (std::size_t i = 0; i < kDigits && i < id.size(); ++i) n = n * 10 + (id[i] - '0');
  return n;
}

}  // namespace pinhole::acquisition::daemon
