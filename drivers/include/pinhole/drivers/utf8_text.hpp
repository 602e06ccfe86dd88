#pragma once
// Text that JSON and OME-XML can carry: well-formed UTF-8 (no overlong forms,
// no surrogates, nothing past U+10FFFF) without the control characters XML 1.0
// forbids. Config values are checked with it when read, so a bad byte is
// refused at its key instead of failing a scan in the JSON or TIFF writer.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace pinhole::drivers {

struct TextFault {
  std::size_t offset = 0;  // of the first byte that is not allowed
  std::string what;        // "byte 0xFF is not UTF-8", "control character U+0001"
};

// Nothing when `text` is fine.
std::optional<TextFault> find_text_fault(std::string_view text);

// `text` as an error message may quote it: bytes that are not UTF-8 and
// control characters as \xNN, cut to `max_bytes` with "..." after.
std::string printable_text(std::string_view text, std::size_t max_bytes = 120);

}  // namespace pinhole::drivers
