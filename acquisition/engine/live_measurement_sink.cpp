#include "pinhole/acquisition/engine/live_measurement_sink.hpp"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>

#include "pinhole/acquisition/engine/scan_runner.hpp"

namespace pinhole::acquisition {

namespace {
double thread_cpu_s() {
  timespec t{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + double(t.tv_nsec) * 1e-9;
}

// The provisional work takes only cores nothing else wants.
void run_only_when_idle() {
  sched_param none{};
  ::pthread_setschedparam(::pthread_self(), SCHED_IDLE, &none);
}

// The shortest interval between numbers: shorter ones would leave the
// provisional work no time between sends, and its thread would spin.
constexpr double kMinInterval_s = 0.01;

LiveOptions with_min_interval(LiveOptions options) {
  options.interval_s = std::max(options.interval_s, kMinInterval_s);
  return options;
}

bool same_numbers(const LiveMeasurement& a, const LiveMeasurement& b) {
  return a.provisional == b.provisional && a.iso == b.iso && a.slices_seen == b.slices_seen &&
         a.slabs_measured == b.slabs_measured && a.objects.size() == b.objects.size();
}

std::optional<ProvisionalMeasurer> provisional_for(const ScanPlan& plan, int channel_index,
                                                   double px, double py) {
  const processing::MeasureSettings settings = live_measure_settings(plan, channel_index);
  if (settings.iso || plan.channels.at(channel_index).dividing_cubes) return std::nullopt;
  const int passes = plan.passes.count;
  const int level_slices = slices_in_pass(plan.grid.slices, passes, 0);
  if (level_slices < 2) return std::nullopt;
  return ProvisionalMeasurer(MeasureSink::grid_of(plan, px, py, level_slices), settings, passes);
}
}  // namespace

LiveMeasurementSink::LiveMeasurementSink(const ScanPlan& plan, int channel_index, double pixel_x_um,
                                         double pixel_y_um, const MeasureSink& measurer,
                                         Callback callback, LiveOptions options)
    : channel_(plan.channels.at(channel_index).name),
      channel_index_(channel_index),
      slices_(plan.grid.slices),
      measurer_(measurer),
      callback_(std::move(callback)),
      options_(with_min_interval(options)),
      provisional_(provisional_for(plan, channel_index, pixel_x_um, pixel_y_um)) {
  worker_ = std::thread([this] { run(); });
}

LiveMeasurementSink::~LiveMeasurementSink() {
  finish(ScanState::Completed);
}

void LiveMeasurementSink::consume(const FramePtr& frame) {
  if (frame->meta.channel_index != channel_index_) return;
  if (provisional_ && frame->meta.pass == 0) {
    std::lock_guard lock(mutex_);
    incoming_.push_back(frame);
  }
  changed_.notify_one();
}

void LiveMeasurementSink::finish(ScanState) {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_one();
  if (worker_.joinable()) worker_.join();
}

bool LiveMeasurementSink::level_is_final() const {
  return measurer_.snapshot().iso_resolved;
}

std::optional<LiveMeasurement> LiveMeasurementSink::provisional_numbers() const {
  if (!provisional_) return std::nullopt;
  const auto r = provisional_->result();
  if (!r) return std::nullopt;
  LiveMeasurement live;
  live.channel = channel_;
  live.provisional = true;
  live.iso = r->iso;
  live.slices_seen = provisional_->slices_seen();
  live.slices_planned = provisional_->slices_planned();
  live.slabs_measured = r->slabs_measured;
  live.slabs_total = r->slabs_total;
  live.objects = r->objects;
  return live;
}

void LiveMeasurementSink::send(const LiveMeasurement& live) {
  if (callback_) callback_(live);
}

void LiveMeasurementSink::run() {
  if (options_.idle_priority) run_only_when_idle();
  const auto interval = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(options_.interval_s));
  auto next_send = std::chrono::steady_clock::now() + interval;
  std::optional<LiveMeasurement> last_sent;
  bool work_left = false;
  bool held_too_much = false;
  double cpu_s = 0;
  std::vector<FramePtr> frames;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      if (!work_left)
        changed_.wait_until(lock, next_send, [&] { return stopping_ || !incoming_.empty(); });
      if (stopping_) return;
      frames.swap(incoming_);
    }
    const bool final_level = level_is_final();
    if (provisional_ && !final_level && !held_too_much) {
      for (const FramePtr& f : frames) provisional_->add(f);
      held_too_much = provisional_->held_bytes() > options_.held_bytes_limit;
    }
    frames.clear();
    if (std::chrono::steady_clock::now() >= next_send) {
      next_send = std::chrono::steady_clock::now() + interval;
      send_if_changed(final_level, last_sent);
    }
    // Then work in steps (a level estimate, a slice) until the next numbers are
    // due or the budget is spent, also when no frame comes (a paused scan); each
    // step is short, so a stop waits for one at most.
    work_left = false;
    while (provisional_ && !final_level && !held_too_much &&
           std::chrono::steady_clock::now() < next_send) {
      const double wall_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
      if (cpu_s > options_.cpu_fraction * wall_s) {
        work_left = false;  // spent: wait for the next numbers' time
        break;
      }
      {
        std::lock_guard lock(mutex_);
        if (stopping_) return;
      }
      const double before = thread_cpu_s();
      const bool did = provisional_->step();
      cpu_s += thread_cpu_s() - before;
      provisional_cpu_s_ = cpu_s;
      if (!did) {
        work_left = false;
        break;
      }
      work_left = true;
    }
  }
}

void LiveMeasurementSink::send_if_changed(bool final_level,
                                          std::optional<LiveMeasurement>& last_sent) {
  std::optional<LiveMeasurement> live;
  if (final_level) {
    const processing::MeasurementResult r = measurer_.snapshot();
    live = LiveMeasurement{channel_,         false,         r.iso,    r.slices_received, slices_,
                           r.slabs_measured, r.slabs_total, r.objects};
  } else {
    live = provisional_numbers();
  }
  if (!live || (last_sent && same_numbers(*live, *last_sent))) return;
  send(*live);
  last_sent = std::move(live);
}

}  // namespace pinhole::acquisition
