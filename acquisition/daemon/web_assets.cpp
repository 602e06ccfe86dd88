#include "pinhole/acquisition/daemon/web_assets.hpp"

#include <fmt/format.h>

#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "http_reply.hpp"
#include "request_target.hpp"
#include "web_routes.hpp"

namespace pinhole::acquisition::daemon {

namespace fs = std::filesystem;

namespace {
bool has_index(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir / "index.html", ec);
}

std::string content_type_of(const fs::path& file) {
  static const std::map<std::string, std::string> types{{".html", "text/html; charset=utf-8"},
                                                        {".js", "text/javascript; charset=utf-8"},
                                                        {".css", "text/css; charset=utf-8"},
                                                        {".svg", "image/svg+xml"},
                                                        {".png", "image/png"},
                                                        {".json", "application/json"},
                                                        {".map", "application/json"},
                                                        {".yaml", "text/yaml; charset=utf-8"},
                                                        {".txt", "text/plain; charset=utf-8"}};
  const auto it = types.find(file.extension().string());
  return it == types.end() ? "application/octet-stream" : it->second;
}

std::string read_whole(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

struct Asset {
  std::string body;
  std::string type;
};
}  // namespace

bool is_page_request(std::string_view method, std::string_view target) {
  if (method != "GET" && method != "HEAD") return false;
  std::string path;
  std::multimap<std::string, std::string> params;
  split_target(target, path, params);
  constexpr std::string_view kAssets = "/assets/";
  return path == "/" || (path.starts_with(kAssets) && path.size() > kAssets.size() &&
                         path.find('/', kAssets.size()) == std::string::npos);
}

std::optional<fs::path> find_web_dir(const std::string& given, const fs::path& executable) {
  if (!given.empty()) {
    if (!has_index(given))
      throw std::runtime_error(fmt::format("--web-dir {}: holds no index.html", given));
    return fs::absolute(given);
  }
  std::vector<fs::path> candidates;
  std::error_code ec;
  const fs::path exe = fs::canonical(executable, ec);
  if (!ec) candidates.push_back(exe.parent_path().parent_path() / "share" / "pinhole" / "web");
#ifdef PINHOLE_WEB_INSTALL_DIR
  candidates.emplace_back(PINHOLE_WEB_INSTALL_DIR);
#endif
#ifdef PINHOLE_WEB_BUILD_DIR
  candidates.emplace_back(PINHOLE_WEB_BUILD_DIR);
#endif
  for (const fs::path& dir : candidates) {
    if (has_index(dir)) return dir;
  }
  return std::nullopt;
}

void install_web_routes(HttpRouter& router, const fs::path& dir) {
  // Read once: the page is a few files, and no name from a request reaches the file system.
  auto assets = std::make_shared<std::map<std::string, Asset>>();
  if (!dir.empty()) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir / "assets", ec)) {
      if (!entry.is_regular_file()) continue;
      (*assets)[entry.path().filename().string()] = {read_whole(entry.path()),
                                                     content_type_of(entry.path())};
    }
    (*assets)["index.html"] = {read_whole(dir / "index.html"), content_type_of("index.html")};
  }
  const auto serve = [assets](const std::string& name, HttpResponse& res) {
    const auto it = assets->find(name);
    if (it == assets->end()) {
      return reply_error(res, 404,
                         assets->empty()
                             ? "the live view is not installed (pinholed found no web dir; "
                               "build the web_assets target or pass --web-dir)"
                             : fmt::format("no such file: {}", name));
    }
    res.set_header("Cache-Control", "no-cache");
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_content(it->second.body, it->second.type);
  };
  router.add(
      "GET", "/", [serve](const HttpRequest&, HttpResponse& res) { serve("index.html", res); },
      true);
  router.add(
      "GET", R"(/assets/([A-Za-z0-9_.-]+))",
      [serve](const HttpRequest& req, HttpResponse& res) { serve(req.matches[1], res); }, true);
}

}  // namespace pinhole::acquisition::daemon
