#pragma once
// The request line's target split into its decoded path and query parameters.

#include <map>
#include <string>
#include <string_view>

namespace pinhole::acquisition::daemon {

// "%XX" decoded in both; "+" is a space in the query only. A "%" not followed
// by two hex digits stays as it is.
std::string percent_decoded(std::string_view text, bool plus_is_space);

// "/a/b?x=1&y" -> path "/a/b", params {x: "1", y: ""}.
void split_target(std::string_view target, std::string& path,
                  std::multimap<std::string, std::string>& params);

}  // namespace pinhole::acquisition::daemon
