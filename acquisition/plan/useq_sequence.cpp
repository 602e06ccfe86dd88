#include "useq_sequence.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

namespace pinhole::acquisition {
namespace {

using drivers::ConfigNode;

struct Grid {
  double start_um = 0, step_um = 0;
  long long slices = 0;
  bool relative = true;
};

// useq's own count of positions from start to stop in steps (ZPlan.num_positions).
long long positions(double start, double stop, double step) {
  return static_cast<long long>(std::ceil(std::round((stop + step - start) / step * 1e6) / 1e6));
}

Grid evenly_spaced(const ConfigNode& list, bool relative) {
  const std::vector<double> z = list.as_numbers();
  if (z.size() < 2) list.fail("must list at least 2 positions");
  const double step = z[1] - z[0];
  for (std::size_t i = 1; i < z.size(); ++i) {
    if (!(step > 0) ||
        std::abs(z[i] - (z[0] + step * double(i))) > 1e-6 * std::max(1.0, std::abs(z[i]))) {
      list.fail("must be evenly spaced and rising: pinhole scans a uniform z grid from below");
    }
  }
  return {z[0], step, static_cast<long long>(z.size()), relative};
}

Grid read_z_plan(const ConfigNode& z) {
  z.allow_only(
      {"range", "step", "top", "bottom", "above", "below", "relative", "absolute", "go_up"});
  if (z.has("go_up") && !z.child("go_up").as_bool()) {
    z.child("go_up").fail(
        "must be true: pinhole scans from below, so that backlash is taken up one way");
  }
  if (z.has("relative")) return evenly_spaced(z.child("relative"), true);
  if (z.has("absolute")) return evenly_spaced(z.child("absolute"), false);
  Grid g;
  g.step_um = z.positive("step");
  if (z.has("top") || z.has("bottom")) {
    g.start_um = z.number("bottom");
    g.relative = false;
    const double top = z.number("top");
    if (top < g.start_um) z.child("top").fail(fmt::format("must be >= bottom ({})", g.start_um));
    g.slices = positions(g.start_um, top, g.step_um);
  } else if (z.has("above") || z.has("below")) {
    g.start_um = -std::abs(z.number("below"));
    g.slices = positions(g.start_um, std::abs(z.number("above")), g.step_um);
  } else if (z.has("range")) {
    const double range = z.positive("range");
    g.start_um = -range / 2;
    g.slices = positions(g.start_um, range / 2, g.step_um);
  } else {
    z.fail("needs range, top and bottom, above and below, relative or absolute (with step)");
  }
  return g;
}

// 'c' before 'z': every channel a whole stack in turn.
bool stack_sequential(const ConfigNode& root) {
  std::string axes = "tpgcz";  // useq's default
  if (auto order = root.optional_child("axis_order")) {
    if (order->is_sequence()) {
      axes.clear();
      for (const ConfigNode& a : order->elements()) axes += a.as_string();
    } else {
      axes = order->as_string();
    }
    for (char a : axes) {
      if (std::string("tpgcz").find(a) == std::string::npos) {
        order->fail(fmt::format("'{}' is not an axis (t, p, g, c, z)", a));
      }
    }
  }
  const auto c = axes.find('c'), z = axes.find('z');
  return c != std::string::npos && z != std::string::npos && c < z;
}

void refuse_present(const ConfigNode& root, const char* key, const char* why) {
  if (auto n = root.optional_child(key); n && !n->is_null()) {
    const bool empty =
        (n->is_sequence() && n->elements().empty()) || (n->is_map() && n->keys().empty());
    if (!empty) n->fail(why);
  }
}

YAML::Node channel_node(const ConfigNode& c, const std::optional<ConfigNode>& definitions,
                        const std::optional<ConfigNode>& default_measure) {
  std::string config;
  if (c.is_scalar()) {
    config = c.as_string();
  } else {
    c.allow_only(
        {"config", "group", "exposure", "do_stack", "z_offset", "acquire_every", "camera"});
    config = c.string("config");
    if (c.has("group") && c.string("group") != "Channel") {
      c.child("group").fail(
          "must be Channel: pinhole maps the configs of the Channel group to its channels");
    }
    if (c.has("do_stack") && !c.child("do_stack").as_bool()) {
      c.child("do_stack").fail("must be true: every pinhole channel is imaged at every z");
    }
    if (c.has("z_offset") && c.number("z_offset") != 0) {
      c.child("z_offset").fail("must be 0: pinhole images every channel at the same z positions");
    }
    if (c.has("acquire_every") && c.child("acquire_every").as_integer() != 1) {
      c.child("acquire_every").fail("must be 1: pinhole has no time-lapse to skip frames of");
    }
    if (auto camera = c.optional_child("camera"); camera && !camera->is_null()) {
      camera->fail("must be null: the hardware profile names pinhole's detector");
    }
  }
  if (!definitions || !definitions->has(config)) {
    c.fail(
        fmt::format("names config '{}', which metadata.pinhole.channels does not define (its dye, "
                    "laser_power_pct, gain, pixel_dwell_us, ...)",
                    config));
  }
  const ConfigNode d = definitions->child(config);
  if (!d.is_map())
    d.fail("must be a mapping of the channel's pinhole keys (dye, laser_power_pct, gain, ...)");
  if (d.has("name")) d.child("name").fail("is the config name; leave it out");
  // The definition itself becomes the channel, so that the plan's errors point into it.
  YAML::Node node = d.yaml();
  if (!node["dye"]) node["dye"] = config;  // a config named after its dye
  node["name"] = config;
  if (!c.is_scalar()) {
    if (auto e = c.optional_child("exposure"); e && !e->is_null()) {
      if (node["pixel_dwell_us"] || node["exposure_us"]) {
        e->fail(
            "is given twice: here and as the channel's pixel_dwell_us / exposure_us in "
            "metadata.pinhole");
      }
      node["exposure_us"] = e->as_number() * 1000.0;  // useq's exposure is in ms
    }
  }
  if (!node["measure"] && default_measure) node["measure"] = default_measure->yaml();
  return node;
}

}  // namespace

bool is_useq_sequence(const ConfigNode& root) {
  if (!root.is_map() || root.has("stack") || root.has("scans")) return false;
  return root.has("z_plan") || root.has("axis_order") ||
         (root.has("metadata") && root.child("metadata").is_map() &&
          root.child("metadata").has("pinhole"));
}

ConfigNode plan_of_useq_sequence(const ConfigNode& root) {
  root.allow_only({"metadata", "axis_order", "stage_positions", "grid_plan", "channels",
                   "time_plan", "z_plan", "autofocus_plan", "setup", "keep_shutter_open_across"});
  refuse_present(root, "stage_positions", "must be empty: pinhole images one field of view");
  refuse_present(root, "grid_plan", "must be null: pinhole images one field of view");
  refuse_present(root, "time_plan", "must be null: pinhole has no time-lapse yet");
  refuse_present(root, "autofocus_plan", "must be null: pinhole has no autofocus");
  refuse_present(root, "setup", "must be null: pinhole's plan sets the hardware up");
  refuse_present(root, "keep_shutter_open_across",
                 "must be empty: pinhole's light path opens per frame");
  const ConfigNode metadata = root.child("metadata");
  const ConfigNode pinhole = metadata.child("pinhole");
  pinhole.allow_only({"name", "description", "hardware", "dyes", "simulation", "detector", "stack",
                      "measure", "channels"});

  YAML::Node plan;
  const std::string stem = std::filesystem::path(root.source()).stem().stem().string();
  plan["name"] = pinhole.has("name") ? pinhole.yaml()["name"]
                                     : YAML::Node(stem.empty() ? "useq-sequence" : stem);
  for (const char* k : {"description", "hardware", "dyes", "simulation", "detector"}) {
    if (pinhole.has(k)) plan[k] = pinhole.yaml()[k];
  }
  const Grid grid = read_z_plan(root.child("z_plan"));
  YAML::Node stack;
  if (auto extra = pinhole.optional_child("stack")) {
    extra->allow_only({"passes", "direction", "settle", "backlash"});
    for (const std::string& k : extra->keys()) stack[k] = extra->yaml()[k];
  }
  stack["start_um"] = grid.start_um;
  stack["step_um"] = grid.step_um;
  stack["slices"] = grid.slices;
  if (grid.relative) stack["relative_to"] = "focus";
  plan["stack"] = stack;
  plan["channel_order"] = stack_sequential(root) ? "stack-sequential" : "frame-sequential";

  const ConfigNode channels = root.child("channels");
  const auto definitions = pinhole.optional_child("channels");
  if (definitions && !definitions->is_map())
    definitions->fail("must map config names to channel keys");
  const auto default_measure = pinhole.optional_child("measure");
  YAML::Node list(YAML::NodeType::Sequence);
  for (const ConfigNode& c : channels.elements())
    list.push_back(channel_node(c, definitions, default_measure));
  plan["channels"] = list;
  if (definitions) {
    for (const std::string& config : definitions->keys()) {
      bool used = false;
      for (const YAML::Node& c : list) used |= c["name"].as<std::string>() == config;
      if (!used) definitions->child(config).fail("is not a config of the sequence's channels");
    }
  }
  return root.with_document(plan);
}

}  // namespace pinhole::acquisition
