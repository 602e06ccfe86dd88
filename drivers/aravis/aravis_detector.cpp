#include "pinhole/drivers/aravis/aravis_detector.hpp"

#include <arv.h>

#include <cmath>
#include <cstring>
#include <mutex>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "pinhole/drivers/device_error.hpp"

namespace pinhole::drivers::aravis {

namespace {

// Aravis keeps one process-wide device list; guard its updates.
std::mutex& list_mutex() {
  static std::mutex m;
  return m;
}

std::string take_error(GError*& e) {
  std::string s = e ? e->message : "unknown error";
  if (e) g_clear_error(&e);
  return s;
}

std::string text(const char* s) { return s ? s : ""; }

ArvPixelFormat to_arv(PixelFormat f) { return f == PixelFormat::Mono16 ? ARV_PIXEL_FORMAT_MONO_16 : ARV_PIXEL_FORMAT_MONO_8; }

std::int64_t now_ns() { return g_get_real_time() * 1000; }

}  // namespace

AravisConfig AravisConfig::from_config(const ConfigNode& s) {
  s.allow_only({"driver", "name", "device", "fake_interface", "buffers", "trigger", "frame_rate_hz", "gv"});
  AravisConfig c;
  c.name = s.string_or("name", c.name);
  if (auto d = s.optional_child("device")) {
    d->allow_only({"id", "serial", "address"});
    const auto keys = d->keys();
    if (keys.size() != 1) d->fail("must name exactly one of id, serial, address");
    const std::string key = keys.front();
    c.select = key == "id" ? Select::Id : key == "serial" ? Select::Serial : Select::Address;
    c.device = d->string(key);
    if (c.device.empty()) d->child(key).fail("must not be empty");
  }
  c.fake_interface = s.boolean_or("fake_interface", false);
  if (s.has("buffers")) c.buffers = static_cast<int>(s.integer_in("buffers", 2, 1024));
  const std::string trig = s.choice_or("trigger", {"plan", "software", "free-run"}, "plan");
  if (trig == "software") c.trigger = TriggerMode::Software;
  if (trig == "free-run") c.trigger = TriggerMode::FreeRun;
  if (s.has("frame_rate_hz")) c.frame_rate_hz = s.number_in("frame_rate_hz", 0.001, 1e6);
  if (auto gv = s.optional_child("gv")) {
    gv->allow_only({"packet_resend", "packet_size", "packet_timeout_ms", "frame_retention_ms"});
    c.packet_resend = gv->boolean_or("packet_resend", true);
    if (gv->has("packet_size")) c.packet_size = static_cast<int>(gv->integer_in("packet_size", 576, 16384));
    if (gv->has("packet_timeout_ms")) c.packet_timeout_ms = static_cast<int>(gv->integer_in("packet_timeout_ms", 1, 10000));
    if (gv->has("frame_retention_ms")) {
      c.frame_retention_ms = static_cast<int>(gv->integer_in("frame_retention_ms", 1, 60000));
    }
  }
  return c;
}

namespace {

// Aravis's device list, updated now; the caller holds list_mutex().
std::vector<AravisDeviceListing> listed_cameras() {
  arv_update_device_list();
  std::vector<AravisDeviceListing> out;
  const unsigned n = arv_get_n_devices();
  for (unsigned i = 0; i < n; ++i) {
    out.push_back({text(arv_get_device_id(i)), text(arv_get_device_vendor(i)), text(arv_get_device_model(i)),
                   text(arv_get_device_serial_nbr(i)), text(arv_get_device_address(i)),
                   text(arv_get_device_protocol(i))});
  }
  return out;
}

// "id (serial s), ..." for an error message.
std::string ids_and_serials(const std::vector<AravisDeviceListing>& cameras) {
  std::vector<std::string> each;
  for (const auto& c : cameras) each.push_back(fmt::format("{} (serial {})", c.id, c.serial));
  return fmt::format("{}", fmt::join(each, ", "));
}

}  // namespace

std::vector<AravisDeviceListing> list_aravis_cameras(bool include_fake) {
  std::lock_guard lock(list_mutex());
  if (include_fake) arv_enable_interface("Fake");
  return listed_cameras();
}

struct AravisDetector::Impl {
  ArvCamera* camera = nullptr;
  ArvStream* stream = nullptr;
  std::size_t payload = 0;
  ~Impl() {
    if (stream) g_object_unref(stream);
    if (camera) g_object_unref(camera);
  }
};

void* AravisDetector::native_camera() const { return impl_->camera; }

std::pair<int, int> AravisDetector::stream_buffers() const {
  if (!impl_->stream) return {0, 0};
  gint input = 0, output = 0;
  arv_stream_get_n_buffers(impl_->stream, &input, &output);
  return {input, output};
}

AravisDetector::AravisDetector(const AravisConfig& config)
    : CameraDetector(config.name), config_(config), impl_(std::make_unique<Impl>()) {
  std::string open_name;  // what arv_camera_new gets
  const char* how = "";
  {
    std::lock_guard lock(list_mutex());
    if (config_.fake_interface) arv_enable_interface("Fake");
    switch (config_.select) {
      case AravisConfig::Select::First: {
        // The only camera there is: with several, opening whichever Aravis
        // lists first could acquire from the wrong microscope's detector.
        how = "the one camera";
        const auto cameras = listed_cameras();
        if (cameras.empty()) fail("open the one camera", "no cameras found");
        if (cameras.size() > 1) {
          fail("open the one camera", fmt::format("{} cameras found: {}; give `device: {{serial: ...}}` (or id, "
                                                  "address)", cameras.size(), ids_and_serials(cameras)));
        }
        open_name = cameras[0].id;
        break;
      }
      case AravisConfig::Select::Id: how = "id"; open_name = config_.device; break;
      case AravisConfig::Select::Address: how = "address"; open_name = config_.device; break;
      case AravisConfig::Select::Serial: {
        how = "serial";
        const auto cameras = listed_cameras();
        for (const auto& c : cameras) {
          if (c.serial == config_.device) open_name = c.id;
        }
        if (open_name.empty()) {
          fail(fmt::format("open serial {}", config_.device),
               cameras.empty() ? "no cameras found" : "not found; cameras: " + ids_and_serials(cameras));
        }
        break;
      }
    }
  }
  GError* e = nullptr;
  impl_->camera = arv_camera_new(open_name.empty() ? nullptr : open_name.c_str(), &e);
  if (!impl_->camera) {
    fail(fmt::format("open {} {}", how, open_name), take_error(e));
  }
  ArvCamera* cam = impl_->camera;
  auto has = [&](const char* feature) { return arv_camera_is_feature_available(cam, feature, nullptr) != FALSE; };
  identity_.vendor = text(arv_camera_get_vendor_name(cam, nullptr));
  identity_.model = text(arv_camera_get_model_name(cam, nullptr));
  identity_.serial = text(arv_camera_get_device_serial_number(cam, nullptr));
  for (const char* feature : {"DeviceFirmwareVersion", "DeviceVersion"}) {
    if (identity_.firmware.empty() && has(feature)) identity_.firmware = text(arv_camera_get_string(cam, feature, nullptr));
  }
  device_id_ = text(arv_camera_get_device_id(cam, nullptr));
  identity_.connection = fmt::format("{} {}", arv_camera_is_gv_device(cam)   ? "GigE Vision"
                                              : arv_camera_is_uv_device(cam) ? "USB3 Vision"
                                                                             : "Aravis",
                                     open_name.empty() ? device_id_ : open_name);
  if (has("ExposureTime")) exposure_feature_ = "ExposureTime";
  else if (has("ExposureTimeAbs")) exposure_feature_ = "ExposureTimeAbs";
  if (has("Gain")) gain_feature_ = "Gain";
  else if (has("GainRaw")) {
    gain_feature_ = "GainRaw";
    gain_is_integer_ = true;
  }
  has_black_level_ = has("BlackLevel");
  if (exposure_feature_.empty()) fail("open", fmt::format("{} {} has neither ExposureTime nor ExposureTimeAbs", identity_.vendor,
                          identity_.model));
  if (config_.packet_size > 0 && arv_camera_is_gv_device(cam)) {
    arv_camera_gv_set_packet_size(cam, config_.packet_size, &e);
    if (e) fail(fmt::format("GevSCPSPacketSize = {}", config_.packet_size), take_error(e));
  }
  spdlog::info("{}: {} {} serial {} ({}), exposure via {}, gain via {}", config_.name, identity_.vendor, identity_.model, identity_.serial,
               device_id_, exposure_feature_, gain_feature_.empty() ? "(none)" : gain_feature_);
}

AravisDetector::~AravisDetector() {
  if (running_) {
    try {
      stop();
    } catch (const std::exception& ex) {
      spdlog::warn("{}: stopping on close: {}", config_.name, ex.what());
    }
  }
}

void AravisDetector::configure(const DetectorSettings& s) {
  if (running_) fail("configure", "refused while acquiring; stop() first");
  ArvCamera* cam = impl_->camera;
  GError* e = nullptr;
  const char* fmt_name = s.format == PixelFormat::Mono16 ? "Mono16" : "Mono8";
  arv_camera_set_pixel_format(cam, to_arv(s.format), &e);
  if (e) fail(fmt::format("PixelFormat = {}", fmt_name), take_error(e));
  const ArvPixelFormat got = arv_camera_get_pixel_format(cam, &e);
  if (e) fail("PixelFormat", take_error(e));
  if (got != to_arv(s.format)) {
    fail(fmt::format("PixelFormat = {}", fmt_name),
         fmt::format("camera kept {}", text(arv_camera_get_pixel_format_as_string(cam, nullptr))));
  }

  gint sensor_w = 0, sensor_h = 0;
  arv_camera_get_sensor_size(cam, &sensor_w, &sensor_h, &e);
  if (e) g_clear_error(&e);  // not every camera has SensorWidth; the read-back check still holds
  const Roi& r = s.roi;
  const std::string roi_command = fmt::format("ROI {}x{} at ({}, {})", r.width, r.height, r.x, r.y);
  if (sensor_w > 0 && (r.x + r.width > static_cast<std::uint32_t>(sensor_w) ||
                       r.y + r.height > static_cast<std::uint32_t>(sensor_h))) {
    fail(roi_command, fmt::format("outside the {}x{} sensor", sensor_w, sensor_h));
  }
  arv_camera_set_region(cam, static_cast<gint>(r.x), static_cast<gint>(r.y), static_cast<gint>(r.width),
                        static_cast<gint>(r.height), &e);
  if (e) fail(roi_command, take_error(e));
  gint x = 0, y = 0, w = 0, h = 0;
  arv_camera_get_region(cam, &x, &y, &w, &h, &e);
  if (e) fail(roi_command, take_error(e));
  if (x != static_cast<gint>(r.x) || y != static_cast<gint>(r.y) || w != static_cast<gint>(r.width) ||
      h != static_cast<gint>(r.height)) {
    fail(roi_command, fmt::format("camera set {}x{} at ({}, {}) (increments or limits)", w, h, x, y));
  }

  {
    double lo = 0, hi = 0;
    arv_camera_get_float_bounds(cam, exposure_feature_.c_str(), &lo, &hi, &e);
    if (e) fail(exposure_feature_, take_error(e));
    const std::string cmd = fmt::format("{} = {} us", exposure_feature_, s.exposure_us);
    if (s.exposure_us < lo || s.exposure_us > hi) fail(cmd, fmt::format("outside [{}, {}] us", lo, hi));
    arv_camera_set_float(cam, exposure_feature_.c_str(), s.exposure_us, &e);
    if (e) fail(cmd, take_error(e));
  }
  if (gain_feature_.empty()) {
    if (s.gain != 0.0) fail(fmt::format("Gain = {}", s.gain), "camera has no Gain or GainRaw");
  } else if (gain_is_integer_) {
    gint64 lo = 0, hi = 0;
    arv_camera_get_integer_bounds(cam, gain_feature_.c_str(), &lo, &hi, &e);
    if (e) fail(gain_feature_, take_error(e));
    const std::string cmd = fmt::format("{} = {}", gain_feature_, s.gain);
    if (s.gain != std::round(s.gain)) fail(cmd, "must be a whole number (raw gain)");
    if (s.gain < static_cast<double>(lo) || s.gain > static_cast<double>(hi)) fail(cmd, fmt::format("outside [{}, {}]", lo, hi));
    arv_camera_set_integer(cam, gain_feature_.c_str(), static_cast<gint64>(s.gain), &e);
    if (e) fail(cmd, take_error(e));
  } else {
    double lo = 0, hi = 0;
    arv_camera_get_float_bounds(cam, gain_feature_.c_str(), &lo, &hi, &e);
    if (e) fail(gain_feature_, take_error(e));
    const std::string cmd = fmt::format("{} = {} dB", gain_feature_, s.gain);
    if (s.gain < lo || s.gain > hi) fail(cmd, fmt::format("outside [{}, {}] dB", lo, hi));
    arv_camera_set_float(cam, gain_feature_.c_str(), s.gain, &e);
    if (e) fail(cmd, take_error(e));
  }
  if (has_black_level_) {
    arv_camera_set_float(cam, "BlackLevel", s.offset, &e);
    if (e) fail(fmt::format("BlackLevel = {}", s.offset), take_error(e));
  } else if (s.offset != 0.0) {
    fail(fmt::format("offset {}", s.offset), "camera has no BlackLevel; use offset 0 in the plan");
  }

  trigger_ = config_.trigger.value_or(s.trigger);
  arv_camera_set_acquisition_mode(cam, ARV_ACQUISITION_MODE_CONTINUOUS, &e);
  if (e) fail("AcquisitionMode = Continuous", take_error(e));
  if (trigger_ == TriggerMode::Software) {
    if (!arv_camera_is_software_trigger_supported(cam, nullptr)) fail("TriggerSource = Software", "not supported");
    arv_camera_set_trigger(cam, "Software", &e);
    if (e) fail("TriggerMode = On, TriggerSource = Software", take_error(e));
  } else {
    arv_camera_clear_triggers(cam, &e);
    if (e) fail("TriggerMode = Off", take_error(e));
    if (config_.frame_rate_hz > 0) {
      arv_camera_set_frame_rate(cam, config_.frame_rate_hz, &e);
      if (e) fail(fmt::format("AcquisitionFrameRate = {}", config_.frame_rate_hz), take_error(e));
    }
  }
  settings_ = s;
  configured_ = true;
}

void AravisDetector::start() {
  if (!configured_) fail("start", "configure() first");
  if (running_) return;
  ArvCamera* cam = impl_->camera;
  GError* e = nullptr;
  const guint payload = arv_camera_get_payload(cam, &e);
  if (e) fail("PayloadSize", take_error(e));
  const std::size_t image = std::size_t{settings_.roi.width} * settings_.roi.height * bytes_per_pixel(settings_.format);
  if (payload < image) fail("PayloadSize", fmt::format("{} bytes, smaller than the {}-byte image", payload, image));
  impl_->payload = payload;
  ArvStream* stream = arv_camera_create_stream(cam, nullptr, nullptr, &e);
  if (!stream) fail("create stream", take_error(e));
  impl_->stream = stream;
  if (ARV_IS_GV_STREAM(stream)) {
    g_object_set(stream, "packet-resend",
                 config_.packet_resend ? ARV_GV_STREAM_PACKET_RESEND_ALWAYS : ARV_GV_STREAM_PACKET_RESEND_NEVER,
                 nullptr);
    if (config_.packet_timeout_ms > 0) g_object_set(stream, "packet-timeout", guint(config_.packet_timeout_ms * 1000), nullptr);
    if (config_.frame_retention_ms > 0) {
      g_object_set(stream, "frame-retention", guint(config_.frame_retention_ms * 1000), nullptr);
    }
  }
  for (int i = 0; i < config_.buffers; ++i) arv_stream_push_buffer(stream, arv_buffer_new(payload, nullptr));
  stats_ = {};
  open_acquisition();
  arv_camera_start_acquisition(cam, &e);
  if (e) {
    const std::string why = take_error(e);
    close_acquisition();
    g_object_unref(impl_->stream);
    impl_->stream = nullptr;
    fail("AcquisitionStart", why);
  }
  running_ = true;
  trigger_time_ns_ = 0;
}

void AravisDetector::trigger() {
  if (!running_) fail("trigger", "not started");
  if (trigger_ == TriggerMode::Software) {
    GError* e = nullptr;
    arv_camera_software_trigger(impl_->camera, &e);
    if (e) fail("TriggerSoftware", take_error(e));
    return;
  }
  // Free-run: the next frame must start after this moment (the stage has settled).
  trigger_time_ns_ = now_ns();
  while (ArvBuffer* b = arv_stream_try_pop_buffer(impl_->stream)) {
    ++stats_.stale;
    if (arv_buffer_get_status(b) == ARV_BUFFER_STATUS_SUCCESS) ++stats_.success;
    arv_stream_push_buffer(impl_->stream, b);
  }
}

Frame AravisDetector::grab(std::chrono::milliseconds timeout) {
  if (!running_) fail("grab", "not started");
  const std::int64_t deadline = g_get_monotonic_time() + std::int64_t{timeout.count()} * 1000;
  const std::uint32_t w = settings_.roi.width, h = settings_.roi.height;
  const std::size_t expected = std::size_t{w} * h * bytes_per_pixel(settings_.format);
  for (;;) {
    const std::int64_t left = deadline - g_get_monotonic_time();
    ArvBuffer* b = left > 0 ? arv_stream_timeout_pop_buffer(impl_->stream, static_cast<guint64>(left)) : nullptr;
    if (!b) {
      ++stats_.grab_timeouts;
      refresh_stream_statistics();
      throw TimeoutError(config_.name, "grab",
                         fmt::format("no complete frame within {} ms ({} buffers not delivered: {} missing packets, "
                                     "{} timeout, {} aborted, {} other)",
                                     timeout.count(), stats_.not_delivered(), stats_.missing_packets, stats_.timeout,
                                     stats_.aborted, stats_.other_status + stats_.size_mismatch + stats_.wrong_packet_id));
    }
    const ArvBufferStatus status = arv_buffer_get_status(b);
    switch (status) {
      case ARV_BUFFER_STATUS_SUCCESS: ++stats_.success; break;
      case ARV_BUFFER_STATUS_TIMEOUT: ++stats_.timeout; break;
      case ARV_BUFFER_STATUS_MISSING_PACKETS: ++stats_.missing_packets; break;
      case ARV_BUFFER_STATUS_WRONG_PACKET_ID: ++stats_.wrong_packet_id; break;
      case ARV_BUFFER_STATUS_SIZE_MISMATCH: ++stats_.size_mismatch; break;
      case ARV_BUFFER_STATUS_ABORTED: ++stats_.aborted; break;
      default: ++stats_.other_status; break;
    }
    if (status != ARV_BUFFER_STATUS_SUCCESS) {
      spdlog::debug("{}: buffer {} status {}", config_.name, arv_buffer_get_frame_id(b), static_cast<int>(status));
      arv_stream_push_buffer(impl_->stream, b);
      continue;
    }
    if (trigger_ == TriggerMode::FreeRun && trigger_time_ns_ != 0 &&
        static_cast<std::int64_t>(arv_buffer_get_system_timestamp(b)) < trigger_time_ns_) {
      ++stats_.stale;
      arv_stream_push_buffer(impl_->stream, b);
      continue;
    }
    size_t size = 0;
    const void* data = nullptr;
    const bool image = arv_buffer_get_payload_type(b) == ARV_BUFFER_PAYLOAD_TYPE_IMAGE;
    if (image) data = arv_buffer_get_image_data(b, &size);
    // Aravis 0.8's Fake interface fills the pixels but reports a size of 0; its
    // buffers are exactly one image of the configured geometry.
    if (image && data && size == 0 && config_.fake_interface && impl_->payload >= expected) size = expected;
    const bool geometry_ok = image && data && arv_buffer_get_image_width(b) == static_cast<gint>(w) &&
                             arv_buffer_get_image_height(b) == static_cast<gint>(h) &&
                             arv_buffer_get_image_pixel_format(b) == to_arv(settings_.format) && size >= expected;
    if (!geometry_ok) {
      ++stats_.wrong_geometry;
      spdlog::warn("{}: dropped frame {}: {}x{} pixel format 0x{:08x}, {} bytes; expected {}x{} {} ({} bytes)",
                   config_.name, arv_buffer_get_frame_id(b), image ? arv_buffer_get_image_width(b) : 0,
                   image ? arv_buffer_get_image_height(b) : 0,
                   image ? static_cast<unsigned>(arv_buffer_get_image_pixel_format(b)) : 0u, size, w, h,
                   to_string(settings_.format), expected);
      arv_stream_push_buffer(impl_->stream, b);
      continue;
    }
    Frame f;
    f.width = w;
    f.height = h;
    f.format = settings_.format;
    f.pixels.resize(expected);
    std::memcpy(f.pixels.data(), data, expected);
    f.meta.sequence = arv_buffer_get_frame_id(b);
    f.meta.detector = frame_device();
    const guint64 ts = arv_buffer_get_timestamp(b);
    f.meta.detector_time_s = static_cast<double>(ts != 0 ? ts : arv_buffer_get_system_timestamp(b)) * 1e-9;
    arv_stream_push_buffer(impl_->stream, b);
    ++stats_.delivered;
    return f;
  }
}

std::map<std::string, std::uint64_t> AravisDetector::stream_statistics() const {
  ArvStream* s = impl_->stream;
  if (!s) return stats_.stream;  // the stream is gone: what it said when it stopped
  std::map<std::string, std::uint64_t> out;
  guint64 completed = 0, failures = 0, underruns = 0;
  arv_stream_get_statistics(s, &completed, &failures, &underruns);
  out["n_completed_buffers"] = completed;
  out["n_failures"] = failures;
  out["n_underruns"] = underruns;
  const guint n = arv_stream_get_n_infos(s);
  for (guint i = 0; i < n; ++i) {
    if (arv_stream_get_info_type(s, i) == G_TYPE_UINT64) {
      out[text(arv_stream_get_info_name(s, i))] = arv_stream_get_info_uint64(s, i);
    }
  }
  return out;
}

void AravisDetector::refresh_stream_statistics() { stats_.stream = stream_statistics(); }

DetectorCounters AravisDetector::acquisition_counters() const {
  return {{{"delivered", stats_.delivered},
           {"stale", stats_.stale},
           {"grab_timeouts", stats_.grab_timeouts},
           {"success", stats_.success},
           {"timeout", stats_.timeout},
           {"missing_packets", stats_.missing_packets},
           {"wrong_packet_id", stats_.wrong_packet_id},
           {"size_mismatch", stats_.size_mismatch},
           {"aborted", stats_.aborted},
           {"other_status", stats_.other_status},
           {"wrong_geometry", stats_.wrong_geometry}},
          stream_statistics()};
}

AravisStatistics AravisDetector::statistics() {
  refresh_stream_statistics();
  return stats_;
}

void AravisDetector::stop() {
  if (!running_) return;
  running_ = false;
  GError* e = nullptr;
  arv_camera_stop_acquisition(impl_->camera, &e);
  refresh_stream_statistics();
  close_acquisition();
  g_object_unref(impl_->stream);
  impl_->stream = nullptr;
  spdlog::info("{}: stopped; {} frames delivered, {} buffers not delivered ({} missing packets, {} timeout, {} stale)",
               config_.name, stats_.delivered, stats_.not_delivered(), stats_.missing_packets, stats_.timeout,
               stats_.stale);
  if (e) fail("AcquisitionStop", take_error(e));
}

}  // namespace pinhole::drivers::aravis
