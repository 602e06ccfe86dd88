// libFuzzer: hardware profile YAML, validated as `pinhole validate` does
// (drivers looked up, simulated devices built). Bad input must end in ConfigError.
#include <cstdint>

#include "fuzz_support.hpp"
#include "pinhole/acquisition/config_kind.hpp"
#include "pinhole/drivers/config_node.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = pinhole::fuzz::write_input("config/hardware/fuzz.yaml", data, size);
  try {
    pinhole::acquisition::validate_hardware_profile(path);
  } catch (const pinhole::drivers::ConfigError&) {
  }
  return 0;
}
