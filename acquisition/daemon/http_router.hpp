#pragma once
// Which handler answers a request: routes by method and path pattern (a
// regex matched against the whole decoded path), 405 with Allow for a path
// that exists under other methods, fallbacks, then 404.

#include <regex>
#include <set>
#include <string>
#include <vector>

#include "http_exchange.hpp"

namespace pinhole::acquisition::daemon {

class HttpRouter {
 public:
  // Patterns are tried in the order they were first added. A `quick` handler
  // never waits on anything slow (no plan to parse, no file to encode): the
  // server runs it where the request was read instead of handing it on.
  void add(const std::string& method, const std::string& pattern, HttpHandler handler,
           bool quick = false);
  // For requests no route's pattern matched: `methods` on `pattern`.
  void add_fallback(std::set<std::string> methods, const std::string& pattern, HttpHandler handler);

  // Fills req.matches and calls the handler, or answers 405 / 404 itself.
  void dispatch(HttpRequest& req, HttpResponse& res) const;
  // Whether dispatch() would call a quick handler (or answer by itself).
  bool is_quick(const std::string& method, const std::string& path) const;

 private:
  struct Route {
    std::string pattern;
    std::regex regex;
    std::vector<std::pair<std::string, HttpHandler>> by_method;
    std::set<std::string> quick_methods;
  };
  struct Fallback {
    std::set<std::string> methods;
    std::regex regex;
    HttpHandler handler;
  };
  std::vector<Route> routes_;
  std::vector<Fallback> fallbacks_;
};

}  // namespace pinhole::acquisition::daemon
