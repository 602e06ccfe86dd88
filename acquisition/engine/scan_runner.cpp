#include "pinhole/acquisition/engine/scan_runner.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <fstream>

#include "pinhole/acquisition/engine/channel_pair_correction_sink.hpp"
#include "pinhole/acquisition/engine/fault_report.hpp"
#include "pinhole/acquisition/engine/live_measurement_sink.hpp"
#include "pinhole/acquisition/engine/measure_sink.hpp"
#include "pinhole/acquisition/engine/mesh_output.hpp"
#include "pinhole/acquisition/engine/stack_writer_sink.hpp"
#include "pinhole/acquisition/report/chondron_report.hpp"
#include "pinhole/acquisition/report/instrument_report.hpp"
#include "pinhole/acquisition/report/report.hpp"
#include "pinhole/acquisition/storage/durable_file.hpp"
#include "pinhole/acquisition/storage/free_space.hpp"
#include "pinhole/acquisition/version.hpp"

namespace pinhole::acquisition {

namespace {

// Turns frames into progress callbacks; cheap, so it can afford to see every frame.
class ProgressSink final : public FrameSink {
 public:
  ProgressSink(const ScanPlan& plan, std::function<void(const ScanProgress&)> callback,
               const MeasureSink* live)
      : callback_(std::move(callback)), live_(live) {
    progress_.frames_planned = Engine::frames_planned(plan);
    progress_.passes = plan.passes.count;
    slices_ = plan.grid.slices;
  }
  std::string name() const override { return "progress"; }
  void consume(const FramePtr& frame) override {
    ++progress_.frames_done;
    progress_.pass = frame->meta.pass;
    progress_.channel = frame->meta.channel;
    progress_.pass_slice = frame->meta.pass_slice;
    progress_.slices_in_pass = slices_in_pass(slices_, progress_.passes, progress_.pass);
    progress_.scan_time_s = frame->meta.scan_time_s;
    const double per_frame = progress_.scan_time_s / progress_.frames_done;
    progress_.eta_s = per_frame * (progress_.frames_planned - progress_.frames_done);
    if (live_) {
      const processing::MeasurementResult live = live_->snapshot();
      double largest = 0;
      for (const auto& o : live.objects) largest = std::max(largest, o.enclosed_volume_um3);
      progress_.live_volume_um3 = largest;
      progress_.waiting_for_level = !live_->settings().iso && !live.iso_resolved;
    }
    if (callback_) callback_(progress_);
  }

 private:
  ScanProgress progress_;
  int slices_ = 0;
  std::function<void(const ScanProgress&)> callback_;
  const MeasureSink* live_;
};

nlohmann::json counters_json(const std::vector<SinkCounters>& counters) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& c : counters) {
    out.push_back({{"sink", c.sink},
                   {"received", c.received},
                   {"processed", c.processed},
                   {"dropped", c.dropped},
                   {"waits", c.waits},
                   {"queue_high_water", c.queue_high_water},
                   {"error", c.error}});
  }
  return out;
}

nlohmann::json result_summary(const processing::MeasurementResult& r) {
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& o : r.objects) objects.push_back(object_json("", o));
  return {{"iso", r.iso}, {"slabs_measured", r.slabs_measured}, {"objects", objects}};
}

// Fills in what the plan leaves to the instrument: the PSF for blur correction.
ScanPlan resolve_for_instrument(ScanPlan plan, Instrument& instrument) {
  for (ChannelPlan& channel : plan.channels) {
    if (!channel.blur_from_instrument_psf) continue;
    channel.measure_settings.blur_sigma_um = instrument.context->knowledge().psf_sigma_um(
        channel.light.laser_line_nm, channel.dye.emission.peak_nm);
    if (!channel.measure_settings.blur_sigma_um) {
      throw std::runtime_error(fmt::format(
          "channel {}: blur_correction: psf needs an instrument that knows its PSF; give "
          "[sigma_x_um, sigma_y_um, sigma_z_um] instead",
          channel.name));
    }
  }
  return plan;
}

// Where a live measurement's settings come from: the plan (or its defaults),
// but for the PSF the instrument and for the stride the pass count when the
// scan filled them in.
nlohmann::json live_settings_source(const ScanPlan& plan, int channel_index) {
  const ChannelPlan& channel = plan.channels[static_cast<std::size_t>(channel_index)];
  nlohmann::json source = nlohmann::json::object();
  for (const char* key :
       {"iso", "vertices", "ambiguity", "prefilter", "gaussian_sigma_um", "blur_sigma_um",
        "axial_scale", "min_object_um3", "auto_iso_stride", "threads"})
    source[key] = "plan";
  source["blur_sigma_um"] =
      blur_sigma_source(channel) == "none" ? "plan" : blur_sigma_source(channel);
  if (live_measure_settings(plan, channel_index).auto_iso_stride !=
      channel.measure_settings.auto_iso_stride)
    source["auto_iso_stride"] = "passes";
  return source;
}

// A measured channel's queue holds all of its frames up to this, so the
// engine never waits while the measurer takes a burst (the level found at the
// end of pass 1 releases that pass's held slices at once): on a fast instrument
// the measurer catches up during pass 2 instead.
constexpr std::uint64_t kMeasureQueueBytes = std::uint64_t(16) << 20;

std::size_t measure_queue_frames(const ScanPlan& plan, double pixel_um) {
  const std::uint64_t frame =
      std::max<std::uint64_t>(1, stack_layout_of(plan, pixel_um).bytes_per_plane());
  const std::uint64_t all = std::min<std::uint64_t>(kMeasureQueueBytes / frame, plan.grid.slices);
  return static_cast<std::size_t>(std::max<std::uint64_t>(16, all));
}

double ms_between(std::chrono::steady_clock::time_point from,
                  std::chrono::steady_clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

}  // namespace

ScanResult run_scan(const ScanPlan& planned, Instrument& instrument, const ScanOptions& options,
                    ScanControl& control) {
  const auto wall_start = std::chrono::steady_clock::now();
  const ScanPlan plan = resolve_for_instrument(planned, instrument);
  ScanResult result;
  std::filesystem::create_directories(options.out_dir);
  result.stack_path = options.out_dir / (plan.name + ".ome.tif");
  result.report_path = options.out_dir / (plan.name + ".report.json");

  const StackDescription stack{result.stack_path.filename(),
                               static_cast<int>(plan.channels.front().detector.roi.width),
                               static_cast<int>(plan.channels.front().detector.roi.height),
                               plan.grid.slices,
                               {instrument.pixel_um, instrument.pixel_um, plan.grid.step_um},
                               [&] {
                                 std::vector<std::string> names;
                                 for (const auto& c : plan.channels) names.push_back(c.name);
                                 return names;
                               }()};

  // Refused before any device moves; InsufficientSpace says how much is missing.
  require_free_space(options.out_dir, planned_scan_bytes(plan, instrument.pixel_um));
  // Written now, so a scan that dies leaves a report saying it was running (recovery
  // marks it interrupted), and its blocks are kept for the final report on a full disk.
  const ReservedFile report_file(
      result.report_path,
      nlohmann::json(
          {{"scan", {{"plan", plan.source.string()}, {"name", plan.name}, {"state", "running"}}}})
              .dump(2) +
          "\n",
      kReportReserveBytes);

  FrameBus bus;
  bus.set_stall_timeout_s(options.sink_stall_timeout_s);
  OmeTiffWriterOptions writer_options;
  writer_options.classic_limit_bytes = options.classic_tiff_limit_bytes;
  auto writer = std::make_shared<StackWriterSink>(result.stack_path, plan, instrument.pixel_um,
                                                  writer_options);
  bus.add_sink(writer, DeliveryPolicy::Lossless, 16);
  std::vector<std::shared_ptr<MeasureSink>> measurers;
  // A chondron plan that corrects its channels feeds their measurers through the correction.
  const bool corrected = plan.chondron && plan.chondron->corrected();
  std::array<int, 2> corrected_channels{-1, -1};
  std::array<std::shared_ptr<MeasureSink>, 2> corrected_measurers;
  const std::size_t measure_queue = measure_queue_frames(plan, instrument.pixel_um);
  for (int c = 0; c < static_cast<int>(plan.channels.size()); ++c) {
    if (!plan.channels[c].measure) continue;
    auto sink = std::make_shared<MeasureSink>(
        plan, c, instrument.pixel_um, instrument.pixel_um, options.on_measurement, options.out_dir,
        options.multi_pass_held_in_memory_bytes, options.coarse_results);
    measurers.push_back(sink);
    const int role = !corrected                                        ? -1
                     : plan.channels[c].name == plan.chondron->cell    ? 0
                     : plan.channels[c].name == plan.chondron->capsule ? 1
                                                                       : -1;
    if (role < 0) {
      bus.add_sink(sink, DeliveryPolicy::Lossless, measure_queue);
    } else {
      corrected_channels[static_cast<std::size_t>(role)] = c;
      corrected_measurers[static_cast<std::size_t>(role)] = sink;
    }
  }
  std::shared_ptr<ChannelPairCorrectionSink> correction;
  if (corrected) {
    correction = std::make_shared<ChannelPairCorrectionSink>(
        plan, corrected_channels, corrected_measurers,
        ChannelPairCorrection{plan.chondron->unmixing, plan.chondron->bleach_normalisation});
    bus.add_sink(correction, DeliveryPolicy::Lossless, 16);
  }
  if (options.on_live) {
    // Room for every frame: the live sink never makes the engine wait.
    const auto room = static_cast<std::size_t>(Engine::frames_planned(plan)) + 1;
    for (const auto& sink : measurers) {
      const auto it = std::find_if(plan.channels.begin(), plan.channels.end(),
                                   [&](const ChannelPlan& c) { return c.name == sink->channel(); });
      bus.add_sink(std::make_shared<LiveMeasurementSink>(
                       plan, static_cast<int>(it - plan.channels.begin()), instrument.pixel_um,
                       instrument.pixel_um, *sink, options.on_live, options.live),
                   DeliveryPolicy::Lossless, room);
    }
  }
  // Only for a caller that listens: each sink is a thread woken for every frame.
  if (options.on_progress) {
    bus.add_sink(
        std::make_shared<ProgressSink>(plan, options.on_progress,
                                       measurers.empty() ? nullptr : measurers.front().get()),
        DeliveryPolicy::Lossless, 64);
  }

  for (const ExtraSink& extra : options.extra_sinks)
    bus.add_sink(extra.sink, extra.policy, extra.capacity);

  Engine engine(instrument, plan);
  bus.start();
  result.outcome = engine.run(bus, control);
  bus.close(result.outcome.state);
  const auto counters = bus.counters();
  for (const auto& c : counters) {
    if (!c.error.empty() && result.outcome.state != ScanState::Failed) {
      result.outcome.state = ScanState::Failed;
      result.outcome.reason = fmt::format("sink {} failed: {}", c.sink, c.error);
      FaultRecord fault;
      fault.kind = c.disk_full ? "disk_full" : "sink_failed";
      fault.device = c.sink;
      fault.message = result.outcome.reason;
      result.outcome.faults.push_back(fault);
    }
  }

  std::vector<ChannelMeasurement> measured;
  nlohmann::json coarse = nlohmann::json::object();
  nlohmann::json meshes = nlohmann::json::object();
  // Wall time from each channel's last frame to its final result, and from the
  // scan's last frame to the last final result.
  nlohmann::json final_lag = nlohmann::json::object();
  std::optional<std::chrono::steady_clock::time_point> last_final;
  for (const auto& sink : measurers) {
    const auto it = std::find_if(plan.channels.begin(), plan.channels.end(),
                                 [&](const ChannelPlan& c) { return c.name == sink->channel(); });
    const ChannelPlan& channel = *it;
    const auto at = sink->final_at();
    const auto& last =
        result.outcome.last_frame_at[static_cast<std::size_t>(it - plan.channels.begin())];
    if (at && last) final_lag[channel.name] = ms_between(*last, *at);
    if (at && (!last_final || *at > *last_final)) last_final = at;
    measured.push_back({channel.name, channel.dye.name, sink->settings(), sink->snapshot(),
                        sink->dividing_cubes(),
                        live_settings_source(plan, static_cast<int>(it - plan.channels.begin())),
                        channel.local_operator});
    if (auto c = sink->coarse()) coarse[channel.name] = result_summary(*c);
    if (auto mesh = sink->final_mesh()) {
      for (const MeshFile& file : write_channel_meshes(options.out_dir, plan.name, channel.name,
                                                       *mesh, measured.back().result)) {
        meshes[channel.name].push_back(
            {{"object", file.object}, {"file", file.path.filename().string()}});
      }
    }
  }
  // At the stack's middle: a specimen that changes (a time-lapse's) is measured
  // as it was on average while the stack was taken.
  const std::vector<drivers::GroundTruth> truth =
      image_truth(instrument, 0.5 * (result.outcome.started_s + result.outcome.finished_s));
  StackDescription in_frame = stack;  // the ROI's corner, to bring the truth into the stack's frame
  const drivers::Roi& roi = plan.channels.front().detector.roi;
  in_frame.origin_um = {roi.x * instrument.pixel_um, roi.y * instrument.pixel_um, 0.0};
  result.report = measurement_report(in_frame, measured, truth);
  if (!options.plan_warnings.empty()) {
    nlohmann::json warnings = options.plan_warnings;
    for (const auto& w : result.report["warnings"]) warnings.push_back(w);
    result.report["warnings"] = warnings;
  }
  if (plan.chondron)
    result.report["chondron"] =
        chondron_report(*plan.chondron, measured, truth, in_frame.origin_um);
  if (correction) result.report["chondron"]["corrections"] = correction->record();
  result.report["scan"] = {
      {"plan", plan.source.string()},
      {"name", plan.name},
      {"hardware", instrument.profile.string()},
      {"instrument", instrument.name},
      {"software", {{"name", "pinhole"}, {"version", kVersion}}},
      {"state", to_string(result.outcome.state)},
      {"reason", result.outcome.reason},
      {"frames_planned", result.outcome.frames_planned},
      {"frames_acquired", result.outcome.frames_published},
      {"grab_retries", result.outcome.grab_retries},
      {"faults", faults_json(result.outcome.faults)},
      {"fault", fatal_fault_json(result.outcome.faults)},
      {"duration_s", result.outcome.finished_s - result.outcome.started_s},
      {"grid",
       {{"start_um", plan.grid.anchored_at(result.outcome.focus_um.value_or(0.0)).start_um},
        {"step_um", plan.grid.step_um},
        {"slices", plan.grid.slices},
        {"passes", plan.passes.count},
        {"relative_to", plan.grid.relative_to_focus ? "focus" : "absolute"},
        {"focus_um",
         result.outcome.focus_um ? nlohmann::json(*result.outcome.focus_um) : nlohmann::json()}}},
      {"planes_written", writer->planes_written()},
      {"stack_bigtiff", writer->bigtiff()},
      // The z-ordered stack, or the acquisition-order partial file when finishing it failed.
      {"stack_file", std::filesystem::exists(result.stack_path) ||
                             !std::filesystem::exists(writer->partial_path())
                         ? result.stack_path.filename().string()
                         : writer->partial_path().filename().string()},
      {"counters", counters_json(counters)},
      {"coarse", coarse},
      // Wall clock (the instrument's is duration_s): final_after_last_frame_ms is null
      // unless every measured channel got its final result.
      {"timings",
       {{"final_after_last_frame_ms",
         last_final && result.outcome.scan_last_frame_at && final_lag.size() == measurers.size() &&
                 !measurers.empty()
             ? nlohmann::json(ms_between(*result.outcome.scan_last_frame_at, *last_final))
             : nlohmann::json()},
        {"final_after_channel_last_frame_ms", final_lag},
        {"wall_s",
         std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count()}}}};
  result.report["devices"] = devices_json(instrument);
  if (!meshes.empty()) result.report["meshes"] = meshes;

  report_file.write(result.report.dump(2) + "\n");
  return result;
}

}  // namespace pinhole::acquisition
