#include "datasets.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <mutex>
#include <stdexcept>

#include "pinhole/acquisition/engine/measure_sink.hpp"
#include "pinhole/acquisition/engine/scan_runner.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/drivers/config_node.hpp"

namespace pinhole::reproduce {

namespace {

namespace fs = std::filesystem;

void write_text(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path);
  out << text;
  if (!out.flush()) throw std::runtime_error(path.string() + ": cannot write");
}

// The shipped simulated confocal (config/hardware/sim.yaml) at the spec's
// pixel and field, its paths absolute so that the copy runs from DIR/inputs.
fs::path write_hardware(const DataSetSpec& spec, const Paths& paths) {
  const drivers::ConfigNode base =
      drivers::ConfigNode::load_file(paths.config / "hardware" / "sim.yaml");
  YAML::Node root = YAML::Clone(base.yaml());
  YAML::Node sim = root["simulation"];
  sim["pixel_um"] = spec.pixel_um;
  YAML::Node field(YAML::NodeType::Sequence);
  field.push_back(spec.field_px[0]);
  field.push_back(spec.field_px[1]);
  field.SetStyle(YAML::EmitterStyle::Flow);
  sim["field_px"] = field;
  sim["dyes"] = fs::absolute(paths.config / "dyes.yaml").string();
  sim["specimen"] = fs::absolute(spec.specimen).string();
  root["name"] = "sim-confocal-" + spec.name;
  YAML::Emitter out;
  out << root;
  const fs::path path = paths.out / "inputs" / "hardware" / (spec.name + ".yaml");
  write_text(
      path,
      fmt::format(
          "# The simulated confocal of {}, at {} um pixels (written by pinhole reproduce).\n{}\n",
          (paths.config / "hardware" / "sim.yaml").string(), spec.pixel_um, out.c_str()));
  return path;
}

fs::path write_plan(const DataSetSpec& spec, const Paths& paths, const fs::path& hardware) {
  std::string text = fmt::format(
      "# {} (written by pinhole reproduce)\n"
      "name: {}\n"
      "description: \"{}\"\n"
      "hardware: {}\n"
      "dyes: {}\n"
      "simulation: {{specimen: {}}}\n"
      "stack:\n"
      "  start_um: {}\n"
      "  step_um: {}\n"
      "  slices: {}\n",
      spec.description, spec.name, spec.description, fs::absolute(hardware).string(),
      fs::absolute(paths.config / "dyes.yaml").string(), fs::absolute(spec.specimen).string(),
      spec.start_um, spec.step_um, spec.slices);
  if (spec.passes > 1) text += fmt::format("  passes: {}\n", spec.passes);
  text += fmt::format(
      "  settle: {{time_ms: 2}}\n"
      "detector:\n"
      "  format: mono8\n"
      "  roi: {{x: {}, y: {}, width: {}, height: {}}}\n"
      "channels:\n"
      "  - name: green\n"
      "    dye: CMFDA\n"
      "    laser_line_nm: 488\n"
      "    emission_nm: [500, 550]\n"
      "    laser_power_pct: {}\n"
      "    gain: {}              # PMT voltage\n"
      "    offset: 8\n"
      "    pixel_dwell_us: {}\n",
      spec.roi.x, spec.roi.y, spec.roi.width, spec.roi.height, spec.laser_power_pct, spec.gain_v,
      spec.pixel_dwell_us);
  // pinhole's default pipeline, live.
  if (spec.live) {
    text +=
        "    measure: {iso: auto, prefilter: gaussian-3d, blur_correction: psf, min_object_um3: "
        "10}\n";
  }
  const fs::path path = paths.out / "inputs" / "plans" / (spec.name + ".yaml");
  write_text(path, text);
  return path;
}

// A second measurer beside the scan's own, fed the same frames in the same
// order on its sink's thread: what the live display shows after each frame.
class LiveRecorder final : public acquisition::FrameSink {
 public:
  LiveRecorder(const acquisition::ScanPlan& plan, double pixel_um)
      : measure_(plan, 0, pixel_um, pixel_um) {}
  std::string name() const override { return "reproduce:live"; }
  void consume(const acquisition::FramePtr& frame) override {
    measure_.consume(frame);
    LivePoint p;
    p.frames = ++frames_;
    p.pass = frame->meta.pass;
    for (const auto& o : measure_.snapshot().objects)
      p.volume_um3 = std::max(p.volume_um3, o.enclosed_volume_um3);
    const auto coarse = measure_.coarse();
    p.coarse_ready = coarse.has_value();
    std::lock_guard lock(mutex_);
    points_.push_back(p);
    if (coarse && !coarse_) {
      coarse_ = 0.0;
      for (const auto& o : coarse->objects) coarse_ = std::max(*coarse_, o.enclosed_volume_um3);
    }
  }
  std::vector<LivePoint> points() const {
    std::lock_guard lock(mutex_);
    return points_;
  }
  std::optional<double> coarse_volume() const {
    std::lock_guard lock(mutex_);
    return coarse_;
  }

 private:
  acquisition::MeasureSink measure_;
  int frames_ = 0;
  mutable std::mutex mutex_;
  std::vector<LivePoint> points_;
  std::optional<double> coarse_;
};

std::vector<Truth> truth_in_stack(const nlohmann::json& report, const DataSetSpec& spec) {
  std::vector<Truth> out;
  const double x0 = spec.roi.x * spec.pixel_um, y0 = spec.roi.y * spec.pixel_um;
  for (const auto& t : report.value("truth", nlohmann::json::array())) {
    if (!t["dye"].get<std::string>().empty()) continue;  // the whole object's record only
    const auto c = t["centroid_um"].get<std::array<double, 3>>();
    out.push_back({t["object"].get<std::string>(),
                   t["volume_um3"].get<double>(),
                   t["area_um2"].get<double>(),
                   {c[0] - x0, c[1] - y0, c[2]}});
  }
  return out;
}

}  // namespace

double clipped_share_pct(const DataSet& data, double level) {
  acquisition::StackReader reader(data.stack);
  const acquisition::StackInfo& info = reader.info();
  if (info.format != drivers::PixelFormat::Mono8) return 0.0;  // the data sets are 8-bit
  std::uint64_t above = 0, clipped = 0;
  for (int z = 0; z < info.size_z; ++z) {
    const drivers::Frame plane = reader.read_plane(0, z);
    for (std::uint8_t v : plane.pixels) above += v >= level, clipped += v == 255;
  }
  return above == 0 ? 0.0 : 100.0 * static_cast<double>(clipped) / static_cast<double>(above);
}

DataSet simulate_data_set(const DataSetSpec& spec, const Paths& paths,
                          const std::function<void(const std::string&)>& on_frame) {
  DataSet d;
  d.spec = spec;
  const fs::path hardware = write_hardware(spec, paths);
  d.plan = write_plan(spec, paths, hardware);
  const fs::path stacks = paths.out / "stacks";
  fs::create_directories(stacks);
  d.simulate_command = fmt::format("pinhole simulate {} --plan {} --out {}", spec.specimen.string(),
                                   d.plan.string(), (stacks / (spec.name + ".ome.tif")).string());

  acquisition::ScanPlan plan = acquisition::load_plan(d.plan);
  acquisition::Instrument instrument =
      acquisition::open_instrument_for(plan, acquisition::default_registry());
  const acquisition::ChannelPlan& channel = plan.channels.front();
  const auto psf = instrument.context->knowledge().psf_sigma_um(channel.light.laser_line_nm,
                                                                channel.dye.emission.peak_nm);
  if (!psf) throw std::runtime_error(d.plan.string() + ": the instrument cannot tell its PSF");
  d.psf_sigma_um = *psf;

  acquisition::ScanOptions options;
  options.out_dir = stacks;
  options.on_progress = [&](const acquisition::ScanProgress& p) {
    if (on_frame) on_frame(fmt::format("frame {} of {}", p.frames_done, p.frames_planned));
  };
  std::shared_ptr<LiveRecorder> recorder;
  if (spec.live) {
    acquisition::ScanPlan measured = plan;
    measured.channels.front().measure_settings.blur_sigma_um =
        d.psf_sigma_um;  // as the scan runner fills it
    recorder = std::make_shared<LiveRecorder>(measured, instrument.pixel_um);
    options.extra_sinks.push_back({recorder, acquisition::DeliveryPolicy::Lossless, 16});
  }
  acquisition::ScanControl control;
  const acquisition::ScanResult result = acquisition::run_scan(plan, instrument, options, control);
  if (result.outcome.state != acquisition::ScanState::Completed) {
    throw std::runtime_error(fmt::format("the simulated scan {} did not complete: {}",
                                         d.plan.string(), result.outcome.reason));
  }
  d.stack = result.stack_path;
  d.truth = truth_in_stack(result.report, spec);
  if (recorder) {
    d.live = recorder->points();
    d.coarse_volume_um3 = recorder->coarse_volume();
    for (const auto& o : result.report.value("objects", nlohmann::json::array()))
      d.live_final_volume_um3 =
          std::max(d.live_final_volume_um3.value_or(0.0), o["volume_um3"].get<double>());
  }
  return d;
}

}  // namespace pinhole::reproduce
