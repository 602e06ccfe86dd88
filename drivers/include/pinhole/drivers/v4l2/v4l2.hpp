#pragma once
// The V4L2 driver family: `v4l2` detectors.

#include <string>
#include <vector>

#include "pinhole/drivers/registry.hpp"

namespace pinhole::drivers::v4l2 {

void register_drivers(Registry& registry);

// /dev/video* nodes that can capture and stream, for `pinhole devices`.
struct V4l2Listing {
  std::string path;
  std::string card;
  std::string bus_info;
  std::vector<std::string> grey_formats;  // of GREY, Y16 the ones it offers
  // From sysfs, for a USB camera; empty otherwise.
  std::string vendor;   // USB manufacturer string
  std::string serial;
  std::string usb_id;   // "vvvv:pppp"
};
std::vector<V4l2Listing> list_capture_devices();

}  // namespace pinhole::drivers::v4l2
