// Chondron compartments on the argon-laser plan with bleed-through and
// bleaching switched on: the matrix calibrated from single-stain beads imaged
// with the same plan, then cell, total and pericellular volume of several
// chondrons (sizes, orientations, capsule shapes, two bleed-through and
// bleaching levels) within 2 % of the simulator's truth once unmixed and
// bleach-normalised. The same frames measured raw (extra measurers on the
// bus) give the error without the corrections beside it. Prints the table of
// docs/measurement.md ("Chondron compartments: bleed-through and bleaching").
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "pinhole/acquisition/engine/channel_pair_correction.hpp"
#include "pinhole/acquisition/engine/measure_sink.hpp"
#include "pinhole/acquisition/engine/scan_runner.hpp"
#include "pinhole/acquisition/report/chondron_report.hpp"
#include "pinhole/acquisition/report/instrument_report.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/sim/detector_model.hpp"
#include "pinhole/sim/plane_renderer.hpp"
#include "pinhole/sim/sim.hpp"
#include "temp_file.hpp"

using namespace pinhole::acquisition;
namespace processing = pinhole::processing;
namespace sim = pinhole::sim;
namespace drivers = pinhole::drivers;
using nlohmann::json;

namespace {

const std::string kConfig = std::string(PINHOLE_SOURCE_DIR) + "/config";

// A bleed-through and bleaching level: the red channel's emission band and
// the dyes' bleaching rates per unit dose (sim/specimen.hpp).
struct Level {
  const char* name;
  double red_min_nm, red_max_nm;
  double cmfda_rate, texas_red_rate;
};
const Level kStrong{"strong", 560, 660, 0.006, 0.005};
const Level kModerate{"moderate", 585, 700, 0.003, 0.002};

struct Case {
  const Level* level;
  const char* name;  // also the specimen object's name: it seeds the capsule's irregularity
  std::array<double, 3> cell_axes_um;
  double capsule_um;
  std::array<double, 3> orientation_deg;
};

ScanPlan level_plan(const Level& level) {
  ScanPlan plan = load_plan(kConfig + "/scans/chondron-argon.yaml");
  plan.channels[1].light.emission_min_nm = level.red_min_nm;
  plan.channels[1].light.emission_max_nm = level.red_max_nm;
  plan.chondron->unmixing.reset();
  return plan;
}

processing::ChannelStack channel_of(StackReader& reader, int c) {
  std::vector<drivers::Frame> planes;
  for (int z = 0; z < reader.info().size_z; ++z) planes.push_back(reader.read_plane(c, z));
  std::vector<const drivers::Frame*> p;
  for (const auto& f : planes) p.push_back(&f);
  return channel_stack_of(p);
}

// The matrix as `pinhole calibrate bleedthrough` makes it: one bead of each dye, imaged raw.
MixingMatrixFile calibrate(const Level& level, const pinhole::test::TempDir& dir) {
  MixingMatrixFile file;
  file.channels = {"green", "red"};
  const char* beads[2] = {"bead-cmfda.yaml", "bead-texas-red.yaml"};
  for (int d = 0; d < 2; ++d) {
    ScanPlan plan = level_plan(level);
    plan.name = fmt::format("cal-{}-{}", level.name, d);
    plan.chondron.reset();
    for (auto& c : plan.channels) c.measure = false;  // only the stack is needed
    plan.simulated_specimen = kConfig + "/specimens/" + beads[d];
    Instrument instrument = open_instrument_for(plan, default_registry());
    ScanOptions options;
    options.out_dir = dir.path();
    ScanControl control;
    const ScanResult r = run_scan(plan, instrument, options, control);
    EXPECT_EQ(r.outcome.state, ScanState::Completed) << r.outcome.reason;
    StackReader reader(r.stack_path);
    const processing::BleedThroughFit fit =
        processing::fit_bleed_through(channel_of(reader, d), channel_of(reader, 1 - d));
    file.matrix.m[1 - d][d] = fit.slope;
    file.standard_error[1 - d][d] = fit.standard_error;
  }
  file.source = dir.path() / "matrix.yaml";
  return file;
}

// The simulator's own bleed-through for a plan: dye d's ADU in channel c over its ADU in its own
// channel.
double analytic_bleed_through(const ScanPlan& plan, int channel, int dye) {
  const sim::DetectorModel detector(sim::DetectorModelParams::preset("bright"));
  const auto adu = [&](int c, int d) {
    const ChannelPlan& ch = plan.channels[static_cast<std::size_t>(c)];
    const ChannelPlan& own = plan.channels[static_cast<std::size_t>(d)];
    return sim::channel_efficiency(own.dye, ch.light) * ch.detector.pixel_dwell_us *
           detector.adu_per_photon(ch.detector);
  };
  return adu(channel, dye) / adu(dye, dye);
}

struct Errors {
  double cell = 0, total = 0, pericellular = 0;
};
Errors errors_of(const json& chondron) {
  EXPECT_EQ(chondron["chondrons"].size(), 1u) << chondron.dump(1);
  if (chondron["chondrons"].size() != 1 || !chondron["chondrons"][0].contains("error_pct"))
    return {99, 99, 99};
  const json& e = chondron["chondrons"][0]["error_pct"];
  return {e["cell"], e["total"], e["pericellular"]};
}

std::string specimen_for(const Case& c) {
  return fmt::format(
      "name: chondron-case\nbleaching: {{CMFDA: {}, Texas Red: {}}}\nobjects:\n"
      "  - type: chondron\n    name: {}\n    centre_um: [49.8, 49.8, 7.5]\n    orientation_deg: "
      "[{}, {}, {}]\n"
      "    cell: {{semi_axes_um: [{}, {}, {}], dye: CMFDA}}\n"
      "    capsule: {{thickness_um: {}, dye: Texas Red, irregularity: 0.08}}\n",
      c.level->cmfda_rate, c.level->texas_red_rate, c.name, c.orientation_deg[0],
      c.orientation_deg[1], c.orientation_deg[2], c.cell_axes_um[0], c.cell_axes_um[1],
      c.cell_axes_um[2], c.capsule_um);
}

TEST(ChondronCorrectionAccuracy, UnmixedAndBleachNormalisedVolumesWithinTwoPercentOfTruth) {
  const Case cases[] = {
      {&kStrong, "chondron-a", {4.5, 3.5, 3.0}, 1.2, {25, 30, 10}},
      {&kStrong, "chondron-b", {3.5, 3.0, 2.5}, 1.0, {70, -40, 20}},
      {&kModerate, "chondron-c", {4.0, 3.2, 2.8}, 1.3, {-30, 60, 45}},
      {&kModerate, "chondron-d", {4.8, 3.6, 3.1}, 1.3, {10, 80, -20}},
  };
  pinhole::test::TempDir dir;
  std::map<std::string, MixingMatrixFile> matrices;
  std::printf(
      "| case | level | cell, capsule semi-axes um | M[red][CMFDA] | M[green][TR] | CMFDA / TR "
      "pass ratio "
      "| raw cell / total / peri %% | corrected cell / total / peri %% "
      "|\n|---|---|---|---|---|---|---|---|\n");
  double worst_raw = 0;
  for (const Case& c : cases) {
    if (!matrices.count(c.level->name)) {
      MixingMatrixFile m = calibrate(*c.level, dir);
      const ScanPlan plan = level_plan(*c.level);
      // The fit against the simulator's spectra and gains, at 3 % of the leak (and 0.002 absolute).
      for (const auto& [ch, dye] : {std::pair{1, 0}, std::pair{0, 1}}) {
        const double want = analytic_bleed_through(plan, ch, dye);
        EXPECT_NEAR(m.matrix.m[ch][dye], want, 0.03 * want + 0.002)
            << c.level->name << " [" << ch << "][" << dye << "]";
      }
      matrices[c.level->name] = m;
    }
    ScanPlan plan = level_plan(*c.level);
    plan.name = c.name;
    plan.simulated_specimen = dir.write(std::string(c.name) + ".yaml", specimen_for(c));
    plan.chondron->unmixing = matrices[c.level->name];
    plan.chondron->bleach_normalisation = true;
    Instrument instrument = open_instrument_for(plan, default_registry());
    // The raw measurers: the channels as acquired, with the blur correction the scan gives them.
    ScanPlan raw_plan = plan;
    ScanOptions options;
    options.out_dir = dir.path();
    std::vector<std::shared_ptr<MeasureSink>> raw;
    for (int ch = 0; ch < 2; ++ch) {
      ChannelPlan& channel = raw_plan.channels[static_cast<std::size_t>(ch)];
      channel.measure_settings.blur_sigma_um = instrument.context->knowledge().psf_sigma_um(
          channel.light.laser_line_nm, channel.dye.emission.peak_nm);
      raw.push_back(
          std::make_shared<MeasureSink>(raw_plan, ch, instrument.pixel_um, instrument.pixel_um));
      options.extra_sinks.push_back({raw.back(), DeliveryPolicy::Lossless, 16});
    }
    ScanControl control;
    const ScanResult r = run_scan(plan, instrument, options, control);
    ASSERT_EQ(r.outcome.state, ScanState::Completed) << r.outcome.reason;
    const json& chondron = r.report["chondron"];
    ASSERT_TRUE(chondron["corrections"].value("applied", false)) << chondron["corrections"].dump(1);
    const Errors corrected = errors_of(chondron);
    std::vector<ChannelMeasurement> raw_measured;
    for (int ch = 0; ch < 2; ++ch) {
      raw_measured.push_back({raw_plan.channels[std::size_t(ch)].name,
                              raw_plan.channels[std::size_t(ch)].dye.name,
                              raw[std::size_t(ch)]->settings(), raw[std::size_t(ch)]->snapshot()});
    }
    const drivers::Roi& roi = plan.channels.front().detector.roi;
    const Errors uncorrected =
        errors_of(chondron_report(*plan.chondron, raw_measured, image_truth(instrument),
                                  {roi.x * instrument.pixel_um, roi.y * instrument.pixel_um, 0.0}));
    const json& bleach = chondron["corrections"]["bleach_normalisation"];
    const auto& m = matrices[c.level->name].matrix.m;
    std::printf(
        "| %s | %s | %.1f x %.1f x %.1f, %.1f | %.3f | %.4f | %.3f / %.3f | %+.2f / %+.2f / %+.2f "
        "| %+.2f / %+.2f / %+.2f |\n",
        c.name, c.level->name, c.cell_axes_um[0], c.cell_axes_um[1], c.cell_axes_um[2],
        c.capsule_um, m[1][0], m[0][1], bleach["green"]["pass_ratio"].get<double>(),
        bleach["red"]["pass_ratio"].get<double>(), uncorrected.cell, uncorrected.total,
        uncorrected.pericellular, corrected.cell, corrected.total, corrected.pericellular);
    for (const double e : {corrected.cell, corrected.total, corrected.pericellular}) {
      EXPECT_LT(std::abs(e), 2.0) << c.name << "\n" << chondron.dump(1);
    }
    worst_raw = std::max({worst_raw, std::abs(uncorrected.cell), std::abs(uncorrected.total),
                          std::abs(uncorrected.pericellular)});
  }
  // The corrections must matter on these cases, or the bound above shows nothing.
  EXPECT_GT(worst_raw, 3.0);
}

}  // namespace
