// `pinhole devices`: what is attached and usable, with the driver name and the
// keys that select it in a hardware profile.
#include <cstdio>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "pinhole/drivers/aravis/aravis_detector.hpp"
#include "pinhole/drivers/device_error.hpp"
#include "pinhole/drivers/usb/usb.hpp"
#include "pinhole/drivers/v4l2/v4l2.hpp"

namespace pinhole::cli {

namespace {

struct Listing {
  std::string kind;     // detector, stage
  std::string driver;   // registry name for the profile's `driver:`
  std::string device;   // human description
  std::string serial;
  std::string profile;  // YAML that selects it
  std::string note;     // e.g. why it cannot be opened
};

std::string yaml_quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out.push_back('\\');
    out.push_back(c);
  }
  return out + "\"";
}

std::vector<Listing> collect(bool include_fake, std::vector<std::string>& problems) {
  std::vector<Listing> out;
  try {
    for (const auto& c : drivers::aravis::list_aravis_cameras(include_fake)) {
      Listing l{"detector", "aravis", fmt::format("{} {} ({} {})", c.vendor, c.model, c.protocol, c.address),
                c.serial, "", ""};
      if (c.protocol == "Fake") {
        l.profile = fmt::format("driver: aravis, fake_interface: true, device: {{id: {}}}", yaml_quote(c.id));
      } else if (!c.serial.empty()) {
        l.profile = fmt::format("driver: aravis, device: {{serial: {}}}", yaml_quote(c.serial));
      } else {
        l.profile = fmt::format("driver: aravis, device: {{id: {}}}", yaml_quote(c.id));
      }
      out.push_back(std::move(l));
    }
  } catch (const std::exception& e) {
    problems.push_back(fmt::format("aravis: {}", e.what()));
  }
  try {
    for (const auto& v : drivers::v4l2::list_capture_devices()) {
      Listing l{"detector", "v4l2",
                v.usb_id.empty() ? fmt::format("{} ({}, {})", v.card, v.path, v.bus_info)
                                 : fmt::format("{} {} ({}, {}, USB {})", v.vendor, v.card, v.path, v.bus_info, v.usb_id),
                v.serial, "", ""};
      l.profile = fmt::format("driver: v4l2, device: {}", v.path);
      if (v.grey_formats.empty()) l.note = "offers no grey format (GREY, Y16)";
      out.push_back(std::move(l));
    }
  } catch (const std::exception& e) {
    problems.push_back(fmt::format("v4l2: {}", e.what()));
  }
  try {
    for (const auto& c : drivers::usb::list_apt_controllers()) {
      Listing l{"stage", "thorlabs-apt",
                fmt::format("{} (USB bus {} device {}, 0403:faf0)", c.product.empty() ? "Thorlabs APT controller" : c.product,
                            c.bus, c.address),
                c.serial, "", c.error};
      l.profile = c.serial.empty() ? "driver: thorlabs-apt"
                                   : fmt::format("driver: thorlabs-apt, serial: {}", yaml_quote(c.serial));
      out.push_back(std::move(l));
    }
  } catch (const std::exception& e) {
    problems.push_back(fmt::format("usb: {}", e.what()));
  }
  return out;
}

}  // namespace

CLI::App* add_devices_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("devices", "list attached cameras and stages with their profile driver names");
  auto json_out = std::make_shared<bool>(false);
  auto fake = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json_out, "print JSON instead of a table");
  cmd->add_flag("--fake", *fake, "include Aravis's in-process Fake camera");
  cmd->callback([&action, json_out, fake] {
    action = [json_out, fake] {
      std::vector<std::string> problems;
      const std::vector<Listing> found = collect(*fake, problems);
      for (const auto& p : problems) std::fprintf(stderr, "pinhole devices: %s\n", p.c_str());
      if (*json_out) {
        nlohmann::json j = nlohmann::json::array();
        for (const auto& l : found) {
          j.push_back({{"kind", l.kind}, {"driver", l.driver}, {"device", l.device}, {"serial", l.serial},
                       {"profile", l.profile}, {"error", l.note}});
        }
        std::printf("%s\n", j.dump(2).c_str());
      } else if (found.empty()) {
        std::printf("no cameras or stages found (simulated rigs need none: driver: sim)\n");
      } else {
        std::printf("%-8s %-13s %-12s %s\n", "kind", "driver", "serial", "device / profile");
        for (const auto& l : found) {
          std::printf("%-8s %-13s %-12s %s\n", l.kind.c_str(), l.driver.c_str(),
                      l.serial.empty() ? "-" : l.serial.c_str(), l.device.c_str());
          std::printf("%-8s %-13s %-12s   %s: {%s}\n", "", "", "", l.kind.c_str(), l.profile.c_str());
          if (!l.note.empty()) std::printf("%-36s   note: %s\n", "", l.note.c_str());
        }
      }
      return problems.empty() ? kExitOk : kExitFailed;
    };
  });
  return cmd;
}

}  // namespace pinhole::cli
