#pragma once
// GET / (index.html) and GET /assets/NAME from the web dir, read once at start.

#include <filesystem>

#include "http_router.hpp"

namespace pinhole::acquisition::daemon {

// dir empty: / answers 404 saying the page was not built.
void install_web_routes(HttpRouter& router, const std::filesystem::path& dir);

}  // namespace pinhole::acquisition::daemon
