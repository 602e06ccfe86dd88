#include "pinhole/acquisition/plan/scan_plan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "measure_method.hpp"
#include "pinhole/acquisition/plan/schedule.hpp"

namespace pinhole::acquisition {

using drivers::ConfigNode;

std::vector<int> PassPlan::grid_indices(int pass, int slices) const {
  std::vector<int> indices;
  for (int g = pass; g < slices; g += count) indices.push_back(g);
  const bool downwards = direction == PassDirection::Alternating && pass % 2 == 1;
  if (downwards) std::reverse(indices.begin(), indices.end());
  return indices;
}

ZGrid ZGrid::anchored_at(double focus_um) const {
  ZGrid grid = *this;
  if (relative_to_focus) {
    grid.start_um += focus_um;
    grid.relative_to_focus = false;
  }
  return grid;
}

namespace {

// However a plan gives its grid, it has at most this many slices.
constexpr long long kMaxSlices = 100000;

// The z grid, given as start/stop/step, start/step/slices or centre/range/slices,
// in stage positions or (relative_to: focus) as offsets from the focus.
ZGrid read_grid(const ConfigNode& stack) {
  ZGrid grid;
  grid.relative_to_focus =
      stack.choice_or("relative_to", {"absolute", "focus"}, "absolute") == "focus";
  if (stack.has("centre_um") || (grid.relative_to_focus && stack.has("range_um"))) {
    for (const char* k : {"start_um", "stop_um", "step_um"}) {
      if (stack.has(k))
        stack.child(k).fail(
            "cannot be combined with centre_um or range_um (give centre_um, range_um, slices)");
    }
    // Relative to the focus the natural centre is the focus itself.
    const double centre =
        grid.relative_to_focus && !stack.has("centre_um") ? 0.0 : stack.number("centre_um");
    const double range = stack.positive("range_um");
    const long long slices = stack.integer("slices");
    if (slices < 2 || slices > kMaxSlices) {
      stack.child("slices").fail(
          fmt::format("must be between 2 and {} with a range (got {})", kMaxSlices, slices));
    }
    grid.slices = static_cast<int>(slices);
    grid.step_um = range / (slices - 1);
    grid.start_um = centre - range / 2;
  } else {
    grid.start_um = stack.number("start_um");
    grid.step_um = stack.positive("step_um");
    if (stack.has("stop_um") == stack.has("slices")) {
      stack.fail("needs exactly one of stop_um or slices next to start_um and step_um");
    }
    if (stack.has("slices")) {
      const ConfigNode n = stack.child("slices");
      const long long slices = n.as_integer();
      if (slices < 1 || slices > kMaxSlices)
        n.fail(fmt::format("must be between 1 and {} (got {})", kMaxSlices, slices));
      grid.slices = static_cast<int>(slices);
    } else {
      const ConfigNode stop = stack.child("stop_um");
      const double span = stop.as_number() - grid.start_um;
      if (span < 0) stop.fail(fmt::format("must be >= start_um ({})", grid.start_um));
      const double steps = span / grid.step_um;
      // Bounded like an explicit count before anything is rounded or converted (a tiny step gives
      // infinity).
      if (!(steps <= kMaxSlices - 1 + 1e-6 * kMaxSlices)) {
        stop.fail(fmt::format("gives {:.0f} slices at a step of {} um; at most {} are allowed",
                              std::floor(steps) + 1, grid.step_um, kMaxSlices));
      }
      // Accept stop values that are a whole number of steps up to rounding in the file.
      if (std::abs(steps - std::round(steps)) > 1e-6 * std::max(1.0, steps)) {
        stop.fail(fmt::format("must lie a whole number of steps ({} um) above start_um ({} um)",
                              grid.step_um, grid.start_um));
      }
      grid.slices = static_cast<int>(std::round(steps)) + 1;
    }
  }
  return grid;
}

// A negative step reads as "scan downward"; the grid is written bottom-up instead.
void refuse_downward_step(const ConfigNode& stack) {
  const auto step = stack.optional_child("step_um");
  if (!step || !step->is_scalar() || step->as_number() >= 0) return;
  step->fail(
      fmt::format("must be > 0 (got {}): the grid runs upward from start_um, so give the lowest z "
                  "as start_um (and "
                  "stop_um above it); every pass moves upward, or every other pass downward with "
                  "direction: alternating",
                  step->as_string()));
}

SettlePlan read_settle(const ConfigNode& node) {
  node.allow_only({"time_ms", "tolerance_um", "timeout_ms"});
  SettlePlan settle;
  settle.time_ms = node.has("time_ms") ? node.number_in("time_ms", 0, 60000) : 0.0;
  settle.tolerance_um = node.has("tolerance_um") ? node.positive("tolerance_um") : 0.0;
  settle.timeout_ms = node.has("timeout_ms") ? node.number_in("timeout_ms", 1, 600000) : 1000.0;
  if (node.has("timeout_ms") && !node.has("tolerance_um")) {
    node.child("timeout_ms").fail("only applies with tolerance_um (settling by read-back)");
  }
  return settle;
}

drivers::Roi read_roi(const ConfigNode& node) {
  node.allow_only({"x", "y", "width", "height"});
  drivers::Roi roi;
  auto dim = [&](const char* key, long long min, std::uint32_t fallback) -> std::uint32_t {
    if (!node.has(key)) return fallback;
    const ConfigNode v = node.child(key);
    const long long n = v.as_integer();
    if (n < min || n > 65535) v.fail(fmt::format("must be between {} and 65535 (got {})", min, n));
    return static_cast<std::uint32_t>(n);
  };
  roi.x = dim("x", 0, 0);
  roi.y = dim("y", 0, 0);
  roi.width = dim("width", 2, 512);
  roi.height = dim("height", 2, 512);
  return roi;
}

// `local_operator: NAME[:SIZE]` (processing/local_operator.hpp).
std::optional<processing::LocalOperator> read_local_operator(const ConfigNode& node) {
  const auto value = node.optional_child("local_operator");
  if (!value) return std::nullopt;
  if (!value->is_scalar()) value->fail("must be NAME or NAME:SIZE, e.g. median:3");
  try {
    return processing::parse_local_operator(value->as_string());
  } catch (const std::invalid_argument& e) {
    value->fail(e.what());
  }
}

processing::MeasureSettings read_measure(const ConfigNode& node, bool& blur_from_psf,
                                         std::optional<processing::LocalOperator>& local_operator) {
  node.allow_only({"iso", "vertices", "ambiguity", "min_object_um3", "axial_scale", "prefilter",
                   "gaussian_sigma_um", "blur_correction", "mesh", "threads", "method", "min_cube",
                   "levels", "local_operator"});
  local_operator = read_local_operator(node);
  processing::MeasureSettings m;
  m.prefilter = *processing::parse_prefilter(node.choice_or(
      "prefilter", {"none", "median-2d", "median-3d", "gaussian-3d"}, "gaussian-3d"));
  if (auto sigma = node.optional_child("gaussian_sigma_um")) {
    if (m.prefilter != processing::Prefilter::Gaussian3D)
      sigma->fail("only applies with prefilter: gaussian-3d");
    const auto v = sigma->as_numbers();
    if (v.size() != 3 ||
        !(v[0] > 0 && v[1] > 0 && v[2] > 0 && v[0] < 10 && v[1] < 10 && v[2] < 10)) {
      sigma->fail("must be [sigma_x_um, sigma_y_um, sigma_z_um], each > 0 and < 10");
    }
    m.gaussian_sigma_um = {v[0], v[1], v[2]};
  }
  blur_from_psf = false;
  if (auto blur = node.optional_child("blur_correction")) {
    if (blur->is_scalar() && blur->as_string() == "psf") {
      blur_from_psf = true;
    } else if (blur->is_scalar() && blur->as_string() == "none") {
    } else if (blur->is_sequence()) {
      const auto sigma = blur->as_numbers();
      if (sigma.size() != 3 || !(sigma[0] >= 0 && sigma[1] >= 0 && sigma[2] >= 0 &&
                                 sigma[0] + sigma[1] + sigma[2] > 0)) {
        blur->fail("must be [sigma_x_um, sigma_y_um, sigma_z_um], each >= 0 and not all 0");
      }
      m.blur_sigma_um = std::array<double, 3>{sigma[0], sigma[1], sigma[2]};
    } else {
      blur->fail("must be 'psf', 'none' or [sigma_x_um, sigma_y_um, sigma_z_um]");
    }
  }
  if (auto iso = node.optional_child("iso")) {
    if (iso->is_scalar() && iso->as_string() == "auto") {
      m.iso.reset();
    } else {
      // A word that is not `auto` gets the same sentence as a number out of range.
      const std::string expected =
          "must be 'auto' (estimated from the stack) or a number between 0 and 65535";
      double v = 0;
      try {
        v = iso->as_number();
      } catch (const drivers::ConfigError&) {
        const std::string got = iso->is_scalar()     ? "'" + iso->as_string() + "'"
                                : iso->is_sequence() ? "a list"
                                                     : "a mapping";
        iso->fail(fmt::format("{} (got {})", expected, got));
      }
      if (v < 0 || v > 65535) iso->fail(fmt::format("{} (got {})", expected, v));
      m.iso = v;
    }
  }
  const std::string vertices = node.choice_or("vertices", {"exact", "midpoint"}, "exact");
  m.vertices = *processing::parse_vertex_mode(vertices);
  const std::string ambiguity =
      node.choice_or("ambiguity", {"asymptotic", "larger-volume", "smaller-volume"}, "asymptotic");
  m.ambiguity = *processing::parse_ambiguity_mode(ambiguity);
  m.min_object_um3 = node.has("min_object_um3") ? node.number_in("min_object_um3", 0, 1e12) : 0.0;
  m.axial_scale = node.has("axial_scale") ? node.number_in("axial_scale", 0.2, 5.0) : 1.0;
  m.keep_mesh = node.has("mesh") && node.child("mesh").as_bool();
  // Threads of the measurer's parallel mode (the numbers are the same bits for any count).
  m.threads = static_cast<int>(node.has("threads") ? node.integer_in("threads", 1, 64) : 1);
  return m;
}

ChannelPlan read_channel(const ConfigNode& node, const drivers::DyeLibrary& dyes,
                         const drivers::DetectorSettings& shared_detector) {
  node.allow_only({"name", "dye", "laser_line_nm", "laser_power_pct", "emission_nm", "gain",
                   "offset", "exposure_us", "pixel_dwell_us", "averaging", "measure"});
  ChannelPlan ch;
  ch.name = node.string("name");
  if (ch.name.empty()) node.child("name").fail("must not be empty");
  const ConfigNode dye_node = node.child("dye");
  const drivers::Dye* dye = dyes.find(dye_node.as_string());
  if (!dye) {
    std::string known;
    for (const auto& [name, d] : dyes.dyes()) known += (known.empty() ? "" : ", ") + name;
    dye_node.fail(
        fmt::format("names an unknown dye '{}' (known: {})", dye_node.as_string(), known));
  }
  ch.dye = *dye;
  ch.dye_at = ConfigPlace::of(dye_node);
  ch.laser_line_from_dye = !node.has("laser_line_nm");
  ch.laser_line_at =
      ch.laser_line_from_dye ? ch.dye_at : ConfigPlace::of(node.child("laser_line_nm"));
  ch.emission_from_dye = !node.has("emission_nm");
  ch.emission_at = ch.emission_from_dye ? ch.dye_at : ConfigPlace::of(node.child("emission_nm"));

  ch.light.laser_line_nm =
      node.has("laser_line_nm") ? node.number_in("laser_line_nm", 200, 1500) : dye->laser_line_nm;
  if (ch.light.laser_line_nm <= 0)
    node.fail(fmt::format("needs laser_line_nm (dye '{}' has no usual line)", dye->name));
  ch.light.laser_power_pct = node.number_in("laser_power_pct", 0, 100);
  if (auto band = node.optional_child("emission_nm")) {
    const auto range = band->as_numbers();
    if (range.size() != 2 || !(range[0] < range[1]))
      band->fail("must be [min_nm, max_nm] with min < max");
    ch.light.emission_min_nm = range[0];
    ch.light.emission_max_nm = range[1];
    if (range[0] <= ch.light.laser_line_nm) {
      band->fail(
          fmt::format("must lie above the laser line ({} nm), or the detector sees the laser",
                      ch.light.laser_line_nm));
    }
  } else if (dye->emission_max_nm > 0) {
    ch.light.emission_min_nm = dye->emission_min_nm;
    ch.light.emission_max_nm = dye->emission_max_nm;
  } else {
    node.fail(fmt::format("needs emission_nm (dye '{}' has no usual band)", dye->name));
  }

  ch.detector = shared_detector;
  ch.detector.gain = node.number_in("gain", 0, 10000);
  ch.gain_at = ConfigPlace::of(node.child("gain"));
  ch.detector.offset = node.has("offset") ? node.number_in("offset", -65535, 65535) : 0.0;
  if (node.has("exposure_us") && node.has("pixel_dwell_us")) {
    node.child("pixel_dwell_us").fail("cannot be combined with exposure_us (one sets the other)");
  }
  if (!node.has("exposure_us") && !node.has("pixel_dwell_us")) {
    node.fail(
        "needs exposure_us (a camera's time per frame) or pixel_dwell_us (a point scanner's "
        "time on each pixel)");
  }
  if (node.has("pixel_dwell_us"))
    ch.detector.pixel_dwell_us = node.number_in("pixel_dwell_us", 0.01, 1e6);
  else
    ch.detector.exposure_us = node.number_in("exposure_us", 1, 6e7);
  if (node.has("exposure_us")) ch.exposure_at = ConfigPlace::of(node.child("exposure_us"));

  if (auto avg = node.optional_child("averaging")) {
    avg->allow_only({"frames", "mode"});
    const ConfigNode frames = avg->child("frames");
    const long long n = frames.as_integer();
    if (n < 1 || n > 256) frames.fail(fmt::format("must be between 1 and 256 (got {})", n));
    ch.averaging.frames = static_cast<int>(n);
    ch.averaging.sum = avg->choice_or("mode", {"mean", "sum"}, "mean") == "sum";
  }
  if (auto m = node.optional_child("measure")) {
    ch.measure = true;
    ch.measure_settings = read_measure(*m, ch.blur_from_instrument_psf, ch.local_operator);
    ch.dividing_cubes = read_measure_method(*m, ch.measure_settings, ch.blur_from_instrument_psf);
  }
  return ch;
}

// Which measured channel shows the cell and which the capsule.
// The matrix must unmix exactly the cell and capsule channels, and be
// calibrated for the dyes they image.
void check_matrix_channels(const ConfigNode& at, const MixingMatrixFile& matrix,
                           const ChondronChannels& roles,
                           const std::vector<ChannelPlan>& channels) {
  const std::string file = matrix.source.string();
  for (const std::string& name : {roles.cell, roles.capsule}) {
    const int k = matrix.channel_index(name);
    if (k < 0) {
      at.fail(fmt::format("{}: the matrix is for channels {} and {}, not for this plan's {} and {}",
                          file, matrix.channels[0], matrix.channels[1], roles.cell, roles.capsule));
    }
    const std::string& dye = matrix.dyes[static_cast<std::size_t>(k)];
    const auto it = std::find_if(channels.begin(), channels.end(),
                                 [&](const ChannelPlan& c) { return c.name == name; });
    if (!dye.empty() && it->dye.name != dye &&
        std::find(it->dye.aliases.begin(), it->dye.aliases.end(), dye) == it->dye.aliases.end()) {
      at.fail(fmt::format(
          "{}: the matrix was calibrated with {} in channel {}, which this plan images with {}",
          file, dye, name, it->dye.name));
    }
  }
}

ChondronChannels read_chondron(const ConfigNode& node, const std::vector<ChannelPlan>& channels,
                               const PassPlan& passes) {
  node.allow_only({"cell", "capsule", "unmixing", "bleach_normalisation"});
  ChondronChannels roles;
  for (const char* role : {"cell", "capsule"}) {
    const ConfigNode n = node.child(role);
    const std::string name = n.as_string();
    const auto it = std::find_if(channels.begin(), channels.end(),
                                 [&](const ChannelPlan& c) { return c.name == name; });
    if (it == channels.end()) {
      std::string known;
      for (const auto& c : channels) known += (known.empty() ? "" : ", ") + c.name;
      n.fail(fmt::format("names no channel of this plan (channels: {})", known));
    }
    if (!it->measure)
      n.fail(fmt::format("names channel '{}', which is not measured (give it measure:)", name));
    (std::string(role) == "cell" ? roles.cell : roles.capsule) = name;
  }
  if (roles.cell == roles.capsule) node.child("capsule").fail("must be another channel than cell");
  if (auto unmixing = node.optional_child("unmixing")) {
    unmixing->allow_only({"matrix"});
    const ConfigNode m = unmixing->child("matrix");
    roles.unmixing = load_mixing_matrix(m.resolve_path(m.as_string()));
    check_matrix_channels(m, *roles.unmixing, roles, channels);
  }
  if (node.has("bleach_normalisation")) {
    roles.bleach_normalisation = node.child("bleach_normalisation").as_bool();
    if (roles.bleach_normalisation && passes.count < 2) {
      node.child("bleach_normalisation")
          .fail("needs stack.passes >= 2: the bleaching rate comes from the interleaved passes");
    }
  }
  return roles;
}

}  // namespace

TimeLapsePlan read_time_lapse(const ConfigNode& node, const ScanPlan& plan) {
  if (!node.is_map())
    node.fail("must be a map: {interval_s: S, points: N} or {interval_s: S, duration_s: D}");
  node.allow_only({"interval_s", "points", "duration_s"});
  TimeLapsePlan t;
  t.interval_s = node.number_in("interval_s", 0.001, 86400.0);
  t.interval_at = ConfigPlace::of(node.child("interval_s"));
  if (node.has("points") == node.has("duration_s")) {
    node.fail(
        "needs exactly one of points (how many stacks) or duration_s (first to last stack's "
        "start)");
  }
  if (node.has("points")) {
    const ConfigNode n = node.child("points");
    const long long points = n.as_integer();
    if (points < 2 || points > 100000)
      n.fail(fmt::format("must be between 2 and 100000 (got {})", points));
    t.points = static_cast<int>(points);
  } else {
    const ConfigNode n = node.child("duration_s");
    const double duration = node.number_in("duration_s", 0.001, 1e7);
    const double intervals = duration / t.interval_s;
    if (std::abs(intervals - std::round(intervals)) > 1e-6 * std::max(1.0, intervals) ||
        std::round(intervals) < 1) {
      n.fail(fmt::format("must be a whole number of intervals of {} s (got {} s, {:.3f} intervals)",
                         t.interval_s, duration, intervals));
    }
    if (std::round(intervals) + 1 > 100000) n.fail("gives more than 100000 points");
    t.points = static_cast<int>(std::round(intervals)) + 1;
  }
  // Each stack must be over before the next is due; the estimate is the dry run's.
  const double stack_s = estimate(plan, build_schedule(plan)).duration_s;
  if (t.interval_s < stack_s) {
    t.interval_at.fail(fmt::format(
        "is shorter than one stack: the stack takes {:.2f} s (as pinhole scan --dry-run estimates "
        "it), {:.2f} s "
        "more than the interval of {} s; give interval_s of at least {:.1f}, or fewer slices or "
        "channels",
        stack_s, stack_s - t.interval_s, t.interval_s, std::ceil(stack_s * 10.0) / 10.0));
  }
  return t;
}

ScanPlan parse_plan(const ConfigNode& root) {
  root.allow_only({"name", "description", "hardware", "dyes", "simulation", "stack", "detector",
                   "channels", "channel_order", "chondron", "time"});
  ScanPlan plan;
  plan.source = root.source();
  plan.name = root.string("name");
  if (plan.name.empty() || plan.name.find_first_of("/\\") != std::string::npos ||
      plan.name[0] == '.') {
    root.child("name").fail("must be a plain file-name-safe name (no '/', not starting with '.')");
  }
  plan.description = root.string_or("description", "");
  plan.hardware_profile = root.resolve_path(root.string("hardware"));
  plan.dye_library = root.resolve_path(root.string_or("dyes", "../dyes.yaml"));
  if (auto sim = root.optional_child("simulation")) {
    sim->allow_only({"specimen"});
    plan.simulated_specimen = sim->resolve_path(sim->string("specimen"));
    plan.simulation_at = ConfigPlace::of(sim->child("specimen"));
  }

  const ConfigNode stack = root.child("stack");
  stack.allow_only({"start_um", "stop_um", "step_um", "slices", "centre_um", "range_um",
                    "relative_to", "passes", "direction", "settle", "backlash"});
  refuse_downward_step(stack);
  plan.grid = read_grid(stack);
  plan.grid_at = ConfigPlace::of(stack);
  for (const char* first : {"start_um", "centre_um", "range_um"}) {
    if (stack.has(first)) {
      plan.grid_at = ConfigPlace::of(stack.child(first));
      break;
    }
  }
  if (stack.has("passes")) {
    const ConfigNode n = stack.child("passes");
    const long long passes = n.as_integer();
    if (passes < 1 || passes > plan.grid.slices) {
      n.fail(fmt::format("must be between 1 and the number of slices ({}) (got {})",
                         plan.grid.slices, passes));
    }
    plan.passes.count = static_cast<int>(passes);
  }
  plan.passes.direction = stack.choice_or("direction", {"up", "alternating"}, "up") == "up"
                              ? PassDirection::Up
                              : PassDirection::Alternating;
  if (auto settle = stack.optional_child("settle")) plan.settle = read_settle(*settle);
  if (auto backlash = stack.optional_child("backlash")) {
    backlash->allow_only({"overshoot_um"});
    plan.backlash.enabled = true;
    plan.backlash.overshoot_um = backlash->number_in("overshoot_um", 0.001, 1000.0);
  }

  drivers::DetectorSettings detector;
  plan.roi_at = ConfigPlace::of(root);
  if (auto d = root.optional_child("detector")) {
    plan.roi_at = ConfigPlace::of(d->has("roi") ? d->child("roi") : *d);
    d->allow_only({"format", "roi", "frame_timeout_ms"});
    detector.format = d->choice_or("format", {"mono8", "mono16"}, "mono8") == "mono16"
                          ? drivers::PixelFormat::Mono16
                          : drivers::PixelFormat::Mono8;
    if (auto roi = d->optional_child("roi")) detector.roi = read_roi(*roi);
    if (d->has("frame_timeout_ms")) {
      plan.frame_timeout_ms = static_cast<int>(d->number_in("frame_timeout_ms", 1, 600000));
    }
  }

  const drivers::DyeLibrary dyes = [&] {
    try {
      return drivers::DyeLibrary::load(plan.dye_library);
    } catch (const drivers::ConfigError& e) {
      if (e.line() != 0) throw;  // the library's own error, at its own place
      if (!root.has("dyes")) {
        // The default is a path relative to the plan: name it, and where it led.
        root.fail(fmt::format(
            "no dyes: given, so the dye library is ../dyes.yaml from the plan's folder, {}, which "
            "cannot be read ({}); give dyes: PATH (pinhole's is config/dyes.yaml)",
            plan.dye_library.lexically_normal().string(), e.message()));
      }
      root.child("dyes").fail(
          fmt::format("cannot read dye library {}: {}", plan.dye_library.string(), e.message()));
    }
  }();
  const ConfigNode channels = root.child("channels");
  std::set<std::string> names;
  for (const ConfigNode& c : channels.elements()) {
    ChannelPlan ch = read_channel(c, dyes, detector);
    if (!names.insert(ch.name).second)
      c.child("name").fail(fmt::format("repeats channel name '{}'", ch.name));
    plan.channels.push_back(std::move(ch));
  }
  if (plan.channels.empty()) channels.fail("must list at least one channel");
  plan.order = root.choice_or("channel_order", {"frame-sequential", "stack-sequential"},
                              "frame-sequential") == "frame-sequential"
                   ? ChannelOrder::FrameSequential
                   : ChannelOrder::StackSequential;
  for (std::size_t i = 0; i < plan.channels.size(); ++i) {
    if (plan.channels[i].measure && plan.grid.slices < 2) {
      channels.elements()[i].child("measure").fail("needs at least 2 slices in the stack");
    }
    if (plan.channels[i].dividing_cubes && plan.passes.count > 1) {
      channels.elements()[i].child("measure").child("method").fail(fmt::format(
          "dividing-cubes takes the slices in z order: it needs a single pass (the plan has {})",
          plan.passes.count));
    }
  }
  if (auto chondron = root.optional_child("chondron")) {
    plan.chondron = read_chondron(*chondron, plan.channels, plan.passes);
    plan.chondron_at = ConfigPlace::of(*chondron);
  }
  if (auto time = root.optional_child("time")) plan.time = read_time_lapse(*time, plan);
  return plan;
}

ScanPlan load_plan(const std::filesystem::path& path) {
  return parse_plan(ConfigNode::load_file(path));
}

std::ostream& operator<<(std::ostream& os, const ScanPlan& plan) {
  os << fmt::format("plan '{}': {} slices z {}..{} um{} step {} um, {} pass(es), {} channel(s)",
                    plan.name, plan.grid.slices, plan.grid.start_um, plan.grid.stop_um(),
                    plan.grid.relative_to_focus ? " from the focus" : "", plan.grid.step_um,
                    plan.passes.count, plan.channels.size());
  return os;
}

}  // namespace pinhole::acquisition
