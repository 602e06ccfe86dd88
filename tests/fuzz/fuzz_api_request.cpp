// libFuzzer: what the daemon parses out of a request: the submitted plan body
// (plan intake policy; a single plan or a `scans:` series), GET /scans paging
// parameters, scan ids from the path, listen addresses and bearer tokens. Bad
// input must end in ConfigError / ApiError / invalid_argument (a 4xx).
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>

#include "pinhole/acquisition/daemon/api_error.hpp"
#include "pinhole/acquisition/daemon/bearer_token.hpp"
#include "pinhole/acquisition/daemon/listen_address.hpp"
#include "pinhole/acquisition/daemon/plan_intake.hpp"
#include "pinhole/acquisition/daemon/scan_id.hpp"
#include "pinhole/acquisition/daemon/scan_list.hpp"
#include "pinhole/drivers/config_node.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pinhole::acquisition::daemon;
  const std::string text(reinterpret_cast<const char*>(data), size);
  static const PlanIntakePolicy policy = [] {
    PlanIntakePolicy p;
    p.hardware_profile = std::string(PINHOLE_SOURCE_DIR) + "/config/hardware/sim.yaml";
    p.plan_dir = std::string(PINHOLE_SOURCE_DIR) + "/config/scans";
    return p;
  }();
  try {
    parse_submitted_series(text, "request body", policy);
  } catch (const pinhole::drivers::ConfigError&) {
  }
  // The text as a query: name=value pairs split at '&' and the first '='.
  std::multimap<std::string, std::string> params;
  for (std::size_t start = 0; start <= text.size();) {
    std::size_t end = text.find('&', start);
    if (end == std::string::npos) end = text.size();
    const std::string pair = text.substr(start, end - start);
    const std::size_t eq = pair.find('=');
    params.emplace(pair.substr(0, eq), eq == std::string::npos ? "" : pair.substr(eq + 1));
    start = end + 1;
  }
  try {
    const ListQuery q = parse_list_query(params);
    if (q.limit < 1 || q.limit > kMaxListLimit) __builtin_trap();
  } catch (const ApiError& e) {
    if (e.status() != 400) __builtin_trap();
  }
  if (is_valid_scan_id(text)) scan_id_sequence(text);
  try {
    parse_listen_address(text);
  } catch (const std::invalid_argument&) {
  }
  (void)bearer_matches(text, "secret-token-0123456789");
  return 0;
}
