#pragma once
// The live view's files (web/, bundled by the build): where pinholed finds
// them, and which requests are for them. They hold no data, so they are
// served without the token; the page asks for it before it calls the API.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace pinhole::acquisition::daemon {

// `given` (--web-dir) when not empty, else the first folder holding
// index.html of: share/pinhole/web beside the executable's bin/, the
// installed data dir, the build tree's web/dist. Empty when none has it.
// Throws std::runtime_error when `given` has no index.html.
std::optional<std::filesystem::path> find_web_dir(const std::string& given,
                                                  const std::filesystem::path& executable);

// A GET (or HEAD) of the page's own paths, decoded: "/" and "/assets/NAME".
// Nothing else goes without the token, however it is spelled ("/%61pi/...").
bool is_page_request(std::string_view method, std::string_view target);

}  // namespace pinhole::acquisition::daemon
