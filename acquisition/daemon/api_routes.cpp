#include "api_routes.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <fstream>
#include <map>
#include <set>

#include "event_follower.hpp"
#include "http_reply.hpp"
#include "pinhole/acquisition/daemon/api_error.hpp"
#include "pinhole/acquisition/daemon/frame_previews.hpp"
#include "pinhole/acquisition/daemon/scan_id.hpp"
#include "pinhole/acquisition/daemon/scan_list.hpp"
#include "pinhole/acquisition/version.hpp"
#include "pinhole/drivers/utf8_text.hpp"

namespace pinhole::acquisition::daemon {

namespace fs = std::filesystem;
using Request = HttpRequest;
using Response = HttpResponse;

namespace {

constexpr const char* kScan = R"(/api/v1/scans/([^/]+))";

using Handler = HttpHandler;

// Every handler answers errors the same way: ApiError with its status, a bad
// plan with 400 and its position, anything else with 500 (its text goes to the
// log, not to the client: it may name the daemon's files).
Handler guarded(Handler handler) {
  return [handler = std::move(handler)](const Request& req, Response& res) {
    try {
      handler(req, res);
    } catch (const ApiError& e) {
      reply_error(res, e.status(), e.what());
    } catch (const drivers::ConfigError& e) {
      reply_config_error(res, e);
    } catch (const std::exception& e) {
      spdlog::error("{} {}: {}", req.method, drivers::printable_text(req.path), e.what());
      reply_error(res, 500, "internal error in pinholed (its log says what)");
    }
  };
}

std::string not_a_scan_id(const std::string& id) {
  return fmt::format("'{}' is not a scan id (ids look like 000001-bead-single-pass)",
                     drivers::printable_text(id));
}

// The id in the path, refused before it is used for anything.
std::string scan_id_of(const Request& req) {
  const std::string id = req.matches[1];
  if (!is_valid_scan_id(id)) throw ApiError(400, not_a_scan_id(id));
  return id;
}

// Serves a file from the scan's folder piece by piece, so a large stack never sits in memory.
class FileSource : public BodySource {
 public:
  FileSource(const fs::path& path, std::uint64_t size)
      : in_(path, std::ios::binary), left_(size), size_(size) {}
  bool is_open() const { return static_cast<bool>(in_); }
  Piece next() override {
    std::string data(static_cast<std::size_t>(std::min<std::uint64_t>(left_, 256 * 1024)), '\0');
    in_.read(data.data(), static_cast<std::streamsize>(data.size()));
    if (static_cast<std::size_t>(in_.gcount()) != data.size()) {
      throw std::runtime_error(
          "the file shrank while it was sent");  // the server closes the connection
    }
    left_ -= data.size();
    return {std::move(data), left_ == 0};
  }
  void wait_for_more(std::function<void()> wake) override { wake(); }
  std::optional<std::uint64_t> length() const override { return size_; }

 private:
  std::ifstream in_;
  std::uint64_t left_;
  std::uint64_t size_;
};

void reply_file(Response& res, const fs::path& path, const std::string& content_type) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  auto source = ec ? nullptr : std::make_shared<FileSource>(path, size);
  if (!source || !source->is_open()) {
    throw ApiError(404, fmt::format("{} is gone from the state dir", path.filename().string()));
  }
  res.set_header("Content-Disposition",
                 fmt::format("attachment; filename=\"{}\"", path.filename().string()));
  res.content_type = content_type;
  res.source = std::move(source);
}

[[noreturn]] void not_finished(const ScanStatus& s, const char* what) {
  if (!is_terminal(s.state)) {
    throw ApiError(409, fmt::format("scan {} is {}; the {} is there when it ends", s.id,
                                    to_string(s.state), what));
  }
  throw ApiError(404, fmt::format("scan {} ended ({}) without a {}{}{}", s.id, to_string(s.state),
                                  what, s.reason.empty() ? "" : ": ", s.reason));
}

int positive_int_param(const Request& req, const char* name) {
  if (!req.has_param(name)) throw ApiError(400, fmt::format("needs ?{}=N", name));
  const std::string text = req.param(name);
  int value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc{} || end != text.data() + text.size() || value < 1) {
    throw ApiError(400, fmt::format("{} must be a positive integer (got '{}')", name,
                                    drivers::printable_text(text)));
  }
  return value;
}

// Channel names as plans give them; nothing that could step outside a file name.
bool is_valid_channel_param(const std::string& name) {
  return name.size() <= 64 && std::all_of(name.begin(), name.end(), [](unsigned char c) {
           return std::isalnum(c) || c == '-' || c == '_';
         });
}

bool is_plan_content_type(const std::string& type) {
  const std::string base = type.substr(0, type.find(';'));
  static const std::set<std::string> accepted{
      "",
      "application/json",
      "application/yaml",
      "application/x-yaml",
      "text/yaml",
      "text/x-yaml",
      "text/plain",
      "application/x-www-form-urlencoded"};  // curl --data's default
  return accepted.count(base) > 0;
}

// The routes, each guarded.
class RouteTable {
 public:
  explicit RouteTable(HttpRouter& router) : router_(router) {}
  void add(const std::string& method, const std::string& pattern, Handler handler) {
    router_.add(method, pattern, guarded(std::move(handler)));
  }
  // Health, status and control: answered at once, never queued behind a plan being parsed.
  void add_quick(const std::string& method, const std::string& pattern, Handler handler) {
    router_.add(method, pattern, guarded(std::move(handler)), true);
  }

 private:
  HttpRouter& router_;
};

}  // namespace

void install_api_routes(HttpRouter& router, ApiContext& ctx) {
  ScanService& service = ctx.service;
  auto previews = std::make_shared<FramePreviews>();
  RouteTable routes(router);

  routes.add_quick("GET", "/api/v1/health", [&ctx, &service](const Request&, Response& res) {
    auto c = service.counters(false);
    reply_json(
        res, 200,
        {{"status", "ok"},
         {"version", kVersion},
         {"instrument", service.instrument_name()},
         {"queue_depth", c.queue_depth},
         {"running", c.scans_by_state[JobState::Running]},
         {"uptime_s",
          std::chrono::duration<double>(std::chrono::steady_clock::now() - ctx.started).count()}});
  });
  routes.add_quick("GET", "/api/v1/devices", [&service](const Request&, Response& res) {
    reply_json(res, 200, service.devices());
  });
  routes.add("GET", "/api/v1/metrics", [&ctx, &service](const Request&, Response& res) {
    const double uptime =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - ctx.started).count();
    res.set_content(prometheus_text(service.counters(), ctx.response_counts(), uptime),
                    "text/plain; version=0.0.4; charset=utf-8");
  });

  routes.add("GET", "/api/v1/scans", [&service](const Request& req, Response& res) {
    const ListQuery query = parse_list_query(req.params);
    const ScanPage page = service.list(query);
    nlohmann::json scans = nlohmann::json::array();
    for (const ScanStatus& s : page.scans) scans.push_back(summary_json(s));
    reply_json(
        res, 200,
        {{"scans", scans},
         {"total", page.total},
         {"next", page.next_after.empty() ? nlohmann::json()
                                          : nlohmann::json(query.next_path(page.next_after))},
         {"evicted", page.evicted}});
  });
  routes.add("POST", "/api/v1/scans", [&service](const Request& req, Response& res) {
    if (!is_plan_content_type(req.header("Content-Type"))) {
      throw ApiError(415, fmt::format("Content-Type {} is not a plan; send YAML or JSON",
                                      drivers::printable_text(req.header("Content-Type"))));
    }
    const Submission sub = service.submit(req.body);
    res.set_header("Location", "/api/v1/scans/" + sub.scans.front().id);
    if (!sub.is_series) return reply_json(res, 201, to_json(sub.scans.front()));
    // A series: every scan it queued, in the order they run.
    nlohmann::json ids = nlohmann::json::array();
    nlohmann::json scans = nlohmann::json::array();
    for (const ScanStatus& s : sub.scans) {
      ids.push_back(s.id);
      scans.push_back(to_json(s));
    }
    reply_json(
        res, 201,
        {{"series", {{"name", sub.series_name}, {"count", sub.scans.size()}, {"scans", ids}}},
         {"scans", scans}});
  });

  routes.add_quick("GET", kScan, [&service](const Request& req, Response& res) {
    reply_json(res, 200, to_json(service.status(scan_id_of(req))));
  });
  routes.add_quick("POST", std::string(kScan) + "/cancel",
                   [&service](const Request& req, Response& res) {
                     const ScanStatus s = service.cancel(scan_id_of(req));
                     reply_json(res, s.state == JobState::Running ? 202 : 200,
                                to_json(s));  // 202: stops at the next slice
                   });
  routes.add_quick("POST", std::string(kScan) + "/pause",
                   [&service](const Request& req, Response& res) {
                     reply_json(res, 200, to_json(service.pause(scan_id_of(req))));
                   });
  routes.add_quick("POST", std::string(kScan) + "/resume",
                   [&service](const Request& req, Response& res) {
                     reply_json(res, 200, to_json(service.resume(scan_id_of(req))));
                   });
  routes.add_quick("GET", std::string(kScan) + "/events",
                   [&ctx, &service](const Request& req, Response& res) {
                     follow_events(res, service, scan_id_of(req), ctx.stopping);
                   });
  routes.add("GET", std::string(kScan) + "/frames/latest",
             [&service, previews](const Request& req, Response& res) {
               const std::string id = scan_id_of(req);
               const FramePreviews::Preview preview =
                   previews->get(id, service.latest_frame(id, req.param("channel")));
               const drivers::FrameMeta& meta = preview.frame->meta;
               res.set_header("X-Pinhole-Channel", meta.channel);
               res.set_header("X-Pinhole-Z-Um", fmt::format("{}", meta.z_readback_um));
               res.set_header("X-Pinhole-Grid-Index", std::to_string(meta.grid_index));
               res.set_header("Cache-Control", "no-store");
               res.set_content(*preview.png, "image/png");
             });
  routes.add("GET", std::string(kScan) + "/stack", [&service](const Request& req, Response& res) {
    const std::string id = scan_id_of(req);
    const ScanStatus s = service.status(id);
    if (!s.stack_file.empty())
      return reply_file(res, service.scan_dir(id) / s.stack_file, "image/tiff");
    if (!s.partial_stack_file.empty()) {
      // What a scan the daemon did not see end left behind: a plain TIFF of the planes in
      // acquisition order.
      res.set_header("X-Pinhole-Stack", "partial");
      return reply_file(res, service.scan_dir(id) / s.partial_stack_file, "image/tiff");
    }
    not_finished(s, "stack");
  });
  routes.add("GET", std::string(kScan) + "/report", [&service](const Request& req, Response& res) {
    const std::string id = scan_id_of(req);
    const ScanStatus s = service.status(id);
    if (s.report_file.empty()) not_finished(s, "report");
    reply_file(res, service.scan_dir(id) / s.report_file, "application/json");
  });
  routes.add("GET", std::string(kScan) + "/mesh", [&service](const Request& req, Response& res) {
    const std::string id = scan_id_of(req);
    const int object = positive_int_param(req, "object");
    const ScanStatus s = service.status(id);
    if (!is_terminal(s.state)) not_finished(s, "mesh");
    // Meshes are NAME.CHANNEL.object-N.ply beside the report, when the measurer writes them;
    // ?channel= picks the channel's (objects of two channels share numbers).
    const std::string channel = req.param("channel");
    if (!channel.empty() && !is_valid_channel_param(channel)) {
      throw ApiError(400,
                     fmt::format("'{}' is not a channel name", drivers::printable_text(channel)));
    }
    const std::string suffix =
        fmt::format("{}.object-{}.ply", channel.empty() ? "" : "." + channel, object);
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(service.scan_dir(id), ec)) {
      const std::string name = entry.path().filename().string();
      if (name.size() > suffix.size() && name.ends_with(suffix))
        return reply_file(res, entry.path(), "application/x-ply");
    }
    throw ApiError(
        404, fmt::format("scan {} has no mesh of object {}: meshes are written only for channels "
                         "whose plan says measure: mesh: true, and only for listed objects",
                         id, object));
  });

  // Anything else under scans/: a bad id (e.g. "../x", decoded from %2F) is 400, a bad sub-path
  // 404.
  router.add_fallback(
      {"GET", "POST"}, R"(/api/v1/scans/(.+))", guarded([](const Request& req, Response& res) {
        const std::string rest = req.matches[1];
        const std::string first = rest.substr(0, rest.find('/'));
        if (!is_valid_scan_id(first)) throw ApiError(400, not_a_scan_id(first));
        reply_error(
            res, 404,
            fmt::format("no such endpoint: {} {}", req.method, drivers::printable_text(req.path)));
      }));
}

}  // namespace pinhole::acquisition::daemon
