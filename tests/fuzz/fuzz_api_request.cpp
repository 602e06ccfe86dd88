// libFuzzer: what the daemon parses out of a request: the submitted plan body
// (plan intake policy), scan ids from the path, listen addresses and bearer
// tokens. Bad input must end in ConfigError / invalid_argument (a 4xx).
#include <cstdint>
#include <stdexcept>
#include <string>

#include "pinhole/acquisition/daemon/bearer_token.hpp"
#include "pinhole/acquisition/daemon/listen_address.hpp"
#include "pinhole/acquisition/daemon/plan_intake.hpp"
#include "pinhole/acquisition/daemon/scan_id.hpp"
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
    parse_submitted_plan(text, "request body", policy);
  } catch (const pinhole::drivers::ConfigError&) {
  }
  if (is_valid_scan_id(text)) scan_id_sequence(text);
  try {
    parse_listen_address(text);
  } catch (const std::invalid_argument&) {
  }
  (void)bearer_matches(text, "secret-token-0123456789");
  return 0;
}
