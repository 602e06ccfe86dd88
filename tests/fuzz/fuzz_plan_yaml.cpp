// libFuzzer: scan plan YAML (plus the dye library and hardware profile it names).
// Bad input must end in drivers::ConfigError (file:line:col); anything else escapes and is a finding.
#include <cstdint>

#include "fuzz_support.hpp"
#include "pinhole/acquisition/config_kind.hpp"
#include "pinhole/drivers/config_node.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = pinhole::fuzz::write_input("config/scans/fuzz.yaml", data, size);
  try {
    pinhole::acquisition::validate_config_file(path);
  } catch (const pinhole::drivers::ConfigError&) {
  }
  return 0;
}
