#pragma once
// Token authentication: `Authorization: Bearer <token>` against the token file.

#include <filesystem>
#include <string>
#include <string_view>

namespace pinhole::acquisition::daemon {

// The first line of the file, surrounding whitespace removed. Throws
// std::runtime_error if it cannot be read, is empty, or is readable by others
// (mode & 077), since then the token is not a secret.
std::string load_token_file(const std::filesystem::path& path);

// Compares in time that depends only on the lengths, so a wrong guess does not
// tell how many leading characters were right.
bool constant_time_equal(std::string_view a, std::string_view b);

// True when `authorization_header` is "Bearer <expected>".
bool bearer_matches(std::string_view authorization_header, std::string_view expected);

}  // namespace pinhole::acquisition::daemon
