#pragma once
// The Aravis driver family: `aravis` detectors.

#include "pinhole/drivers/registry.hpp"

namespace pinhole::drivers::aravis {

void register_drivers(Registry& registry);

}  // namespace pinhole::drivers::aravis
