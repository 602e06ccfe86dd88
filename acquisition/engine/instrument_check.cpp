#include "pinhole/acquisition/engine/instrument_check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "pinhole/sim/spectra.hpp"

namespace pinhole::acquisition {

namespace {

// "36 %", "1.2 %", "0.003 %", "less than 0.001 %".
std::string percent(double fraction) {
  const double p = 100.0 * fraction;
  if (p >= 10) return fmt::format("{:.0f} %", p);
  if (p >= 0.001) return fmt::format("{:.2g} %", p);
  return "less than 0.001 %";
}

std::string instrument_label(const InstrumentTraits& t) {
  return t.name.empty() ? "the instrument (" + t.profile + ")" : t.name + " (" + t.profile + ")";
}

std::string lines_text(const std::vector<double>& lines) {
  return fmt::format("{} nm", fmt::join(lines, ", "));
}

bool has_line(const std::vector<double>& lines, double line) {
  return std::any_of(lines.begin(), lines.end(),
                     [&](double l) { return std::abs(l - line) < 0.5; });
}

// The line of the instrument that excites the dye best, with what it gives.
std::string best_line_advice(const drivers::Dye& dye, const std::vector<double>& lines) {
  double best = -1, best_eff = 0;
  for (double l : lines) {
    const double e = sim::excitation_efficiency(dye.excitation, l);
    if (e > best_eff) best = l, best_eff = e;
  }
  if (best < 0 || best_eff < kRefusedExcitation) {
    return fmt::format("no line of this instrument ({}) excites {}", lines_text(lines), dye.name);
  }
  return fmt::format("its {:g} nm line excites {} at {} (laser_line_nm: {:g})", best, dye.name,
                     percent(best_eff), best);
}

std::string line_text(const ChannelPlan& c) {
  return c.laser_line_from_dye
             ? fmt::format("takes {}'s usual line, {:g} nm (no laser_line_nm given), which",
                           c.dye.name, c.light.laser_line_nm)
             : fmt::format("{:g} nm", c.light.laser_line_nm);
}

std::string band_text(const ChannelPlan& c) {
  return c.emission_from_dye
             ? fmt::format("takes {}'s usual band, {:g}-{:g} nm (no emission_nm given), which",
                           c.dye.name, c.light.emission_min_nm, c.light.emission_max_nm)
             : fmt::format("{:g}-{:g} nm", c.light.emission_min_nm, c.light.emission_max_nm);
}

void check_light(const ChannelPlan& c, const InstrumentTraits& t,
                 std::vector<std::string>& warnings) {
  const double line = c.light.laser_line_nm;
  if (!t.laser_lines_nm.empty() && !has_line(t.laser_lines_nm, line)) {
    c.laser_line_at.fail(fmt::format("{} is not a laser of {}: its lines are {}; {}", line_text(c),
                                     instrument_label(t), lines_text(t.laser_lines_nm),
                                     best_line_advice(c.dye, t.laser_lines_nm)));
  }
  const double excitation = sim::excitation_efficiency(c.dye.excitation, line);
  if (excitation < kRefusedExcitation) {
    c.laser_line_at.fail(fmt::format(
        "{} excites {} at {} of its peak ({:g} nm): the channel would be noise alone; {}",
        line_text(c), c.dye.name, percent(excitation), c.dye.excitation.peak_nm,
        t.laser_lines_nm.empty() ? fmt::format("its usual line is {:g} nm", c.dye.laser_line_nm)
                                 : best_line_advice(c.dye, t.laser_lines_nm)));
  }
  if (excitation < kWeakExcitation) {
    warnings.push_back(c.laser_line_at.describe(
        fmt::format("{} excites {} at only {} of its peak ({:g} nm): expect a dim channel (more "
                    "laser_power_pct or gain)",
                    line_text(c), c.dye.name, percent(excitation), c.dye.excitation.peak_nm)));
  }
  const double lo = c.light.emission_min_nm, hi = c.light.emission_max_nm;
  if (lo <= line) {
    c.emission_at.fail(fmt::format(
        "{} does not lie above the {:g} nm laser line: the detector would see the laser; "
        "give emission_nm above it",
        band_text(c), line));
  }
  if (t.emission_range_nm && (lo < (*t.emission_range_nm)[0] || hi > (*t.emission_range_nm)[1])) {
    c.emission_at.fail(fmt::format(
        "{} is outside what the emission filters of {} pass ({:g}-{:g} nm)", band_text(c),
        instrument_label(t), (*t.emission_range_nm)[0], (*t.emission_range_nm)[1]));
  }
  const double emission = sim::emission_fraction(c.dye.emission, lo, hi);
  const std::string usual =
      c.dye.emission_max_nm > 0
          ? fmt::format("{}'s usual band is {:g}-{:g} nm", c.dye.name, c.dye.emission_min_nm,
                        c.dye.emission_max_nm)
          : fmt::format("{} emits around {:g} nm", c.dye.name, c.dye.emission.peak_nm);
  if (emission < kRefusedEmission) {
    c.emission_at.fail(fmt::format(
        "{} passes {} of {}'s emission (peak {:g} nm): the channel would be noise alone; {}",
        band_text(c), percent(emission), c.dye.name, c.dye.emission.peak_nm, usual));
  }
  if (emission < kWeakEmission) {
    warnings.push_back(c.emission_at.describe(
        fmt::format("{} passes only {} of {}'s emission: expect a dim channel; {}", band_text(c),
                    percent(emission), c.dye.name, usual)));
  }
}

void check_detector(const ScanPlan& plan, const ChannelPlan& c, const InstrumentTraits& t) {
  if (t.point_scanner_default_dwell_us && c.exposure_at) {
    c.exposure_at->fail(
        fmt::format("is a camera's: the detector of {} scans points and dwells on each pixel; give "
                    "pixel_dwell_us instead (its usual dwell: {:g} us)",
                    instrument_label(t), *t.point_scanner_default_dwell_us));
  }
  const double gain = c.detector.gain;
  if (t.gain_range && gain != 0 && (gain < (*t.gain_range)[0] || gain > (*t.gain_range)[1])) {
    c.gain_at.fail(fmt::format(
        "{:g} is outside the detector's range on {}: {:g}..{:g} (the PMT voltage; 0 takes its "
        "default)",
        gain, instrument_label(t), (*t.gain_range)[0], (*t.gain_range)[1]));
  }
  const drivers::Roi& r = c.detector.roi;
  if (t.field_px && (std::uint64_t{r.x} + r.width > (*t.field_px)[0] ||
                     std::uint64_t{r.y} + r.height > (*t.field_px)[1])) {
    plan.roi_at.fail(
        fmt::format("{}x{} at ({}, {}) does not fit the detector's {} x {} field on {}", r.width,
                    r.height, r.x, r.y, (*t.field_px)[0], (*t.field_px)[1], instrument_label(t)));
  }
}

void check_travel(const ScanPlan& plan, const InstrumentTraits& t) {
  if (!t.travel) return;
  const drivers::TravelLimits& travel = *t.travel;
  const double lo = plan.grid.start_um, hi = plan.grid.stop_um();
  if (plan.grid.relative_to_focus) {
    if (hi - lo > travel.max_um - travel.min_um) {
      plan.grid_at.fail(fmt::format(
          "spans {:g} um from the focus, more than the stage's whole travel [{:g}, {:g}] um on {}",
          hi - lo, travel.min_um, travel.max_um, instrument_label(t)));
    }
    return;
  }
  if (lo < travel.min_um || hi > travel.max_um) {
    plan.grid_at.fail(fmt::format(
        "puts z at {:g}..{:g} um, outside the stage's travel [{:g}, {:g}] um on {} (or scan "
        "relative_to: focus)",
        lo, hi, travel.min_um, travel.max_um, instrument_label(t)));
  }
}

void check_specimen(const ScanPlan& plan, const InstrumentTraits& t) {
  if (plan.simulated_specimen) {
    if (!t.images_simulated_specimen) {
      plan.simulation_at.fail(fmt::format(
          "needs a simulated detector, and {} images with a real one", instrument_label(t)));
    }
    if (!std::filesystem::exists(*plan.simulated_specimen)) {
      plan.simulation_at.fail(
          fmt::format("names {}, which does not exist", plan.simulated_specimen->string()));
    }
  } else if (plan.chondron && t.images_simulated_specimen) {
    plan.chondron_at.fail(fmt::format(
        "needs a specimen with chondrons, and without simulation: {{specimen: ...}} the simulated "
        "detector of {} "
        "images its profile's {}; name one, e.g. simulation: {{specimen: "
        "../specimens/chondron.yaml}}",
        instrument_label(t), t.profile_specimen.empty() ? "specimen" : t.profile_specimen));
  }
}

}  // namespace

std::vector<std::string> check_plan_on_instrument(const ScanPlan& plan,
                                                  const InstrumentTraits& instrument) {
  std::vector<std::string> warnings;
  check_specimen(plan, instrument);
  check_travel(plan, instrument);
  for (const ChannelPlan& c : plan.channels) {
    check_light(c, instrument, warnings);
    check_detector(plan, c, instrument);
  }
  return warnings;
}

}  // namespace pinhole::acquisition
