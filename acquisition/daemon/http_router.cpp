#include "http_router.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "http_reply.hpp"
#include "pinhole/drivers/utf8_text.hpp"

namespace pinhole::acquisition::daemon {

namespace {
bool fill_matches(const std::regex& regex, HttpRequest& req) {
  std::smatch m;
  if (!std::regex_match(req.path, m, regex)) return false;
  req.matches.assign(m.begin(), m.end());
  return true;
}
}  // namespace

void HttpRouter::add(const std::string& method, const std::string& pattern, HttpHandler handler,
                     bool quick) {
  auto it = std::find_if(routes_.begin(), routes_.end(),
                         [&](const Route& r) { return r.pattern == pattern; });
  if (it == routes_.end())
    it = routes_.insert(routes_.end(), Route{pattern, std::regex(pattern), {}, {}});
  it->by_method.emplace_back(method, std::move(handler));
  if (quick) it->quick_methods.insert(method);
}

bool HttpRouter::is_quick(const std::string& method, const std::string& path) const {
  for (const Route& route : routes_) {
    if (!std::regex_match(path, route.regex)) continue;
    const bool taken = std::any_of(route.by_method.begin(), route.by_method.end(),
                                   [&](const auto& m) { return m.first == method; });
    return !taken || route.quick_methods.count(method) > 0;  // a 405 is quick too
  }
  return false;  // fallbacks and 404s: rare, and cheap either way
}

void HttpRouter::add_fallback(std::set<std::string> methods, const std::string& pattern,
                              HttpHandler handler) {
  fallbacks_.push_back({std::move(methods), std::regex(pattern), std::move(handler)});
}

void HttpRouter::dispatch(HttpRequest& req, HttpResponse& res) const {
  for (const Route& route : routes_) {
    if (!fill_matches(route.regex, req)) continue;
    std::string allow;
    for (const auto& [method, handler] : route.by_method) {
      if (method == req.method) return handler(req, res);
      allow += (allow.empty() ? "" : ", ") + method;
    }
    res.set_header("Allow", allow);
    return reply_error(
        res, 405,
        fmt::format("{} is not allowed on {} (allowed: {})", drivers::printable_text(req.method),
                    drivers::printable_text(req.path), allow));
  }
  for (const Fallback& f : fallbacks_) {
    if (f.methods.count(req.method) && fill_matches(f.regex, req)) return f.handler(req, res);
  }
  reply_error(res, 404,
              fmt::format("no such endpoint: {} {}", drivers::printable_text(req.method),
                          drivers::printable_text(req.path)));
}

}  // namespace pinhole::acquisition::daemon
