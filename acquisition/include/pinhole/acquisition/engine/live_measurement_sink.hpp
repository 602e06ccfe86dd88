#pragma once
// Sends a channel's live numbers (live_measurement.hpp) while the scan runs,
// at most once per interval: the scan's own measurer's once its level is
// known, before that a provisional measurement's. The sink only holds frames;
// the provisional work runs on a thread of its own at idle priority, within a
// CPU budget, and stops when the scan's level is known or the scan ends, so
// it never holds the scan up.

#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "pinhole/acquisition/engine/live_measurement.hpp"
#include "pinhole/acquisition/engine/measure_sink.hpp"
#include "pinhole/acquisition/engine/provisional_measurer.hpp"

namespace pinhole::acquisition {

class LiveMeasurementSink final : public FrameSink {
 public:
  using Callback = std::function<void(const LiveMeasurement&)>;
  // measurer: the channel's (outlives this sink's finish()); pixel sizes as for it.
  LiveMeasurementSink(const ScanPlan& plan, int channel_index, double pixel_x_um, double pixel_y_um,
                      const MeasureSink& measurer, Callback callback, LiveOptions options = {});
  ~LiveMeasurementSink() override;

  std::string name() const override { return "live:" + channel_; }
  void consume(const FramePtr& frame) override;
  void finish(ScanState state) override;

  // CPU time the provisional measurement took (its thread's), in seconds.
  double provisional_cpu_s() const { return provisional_cpu_s_.load(); }

 private:
  void run();
  bool level_is_final() const;
  void send(const LiveMeasurement& live);
  // The numbers due now (the scan's measurer's at a final level, else the
  // provisional ones), sent unless they are the last sent.
  void send_if_changed(bool final_level, std::optional<LiveMeasurement>& last_sent);
  std::optional<LiveMeasurement> provisional_numbers() const;

  std::string channel_;
  int channel_index_;
  int slices_;  // of the full grid
  const MeasureSink& measurer_;
  Callback callback_;
  LiveOptions options_;
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
  std::optional<ProvisionalMeasurer> provisional_;  // only for an auto iso; the worker's

  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<FramePtr> incoming_;
  bool stopping_ = false;
  std::atomic<double> provisional_cpu_s_{0.0};
  std::thread worker_;
};

}  // namespace pinhole::acquisition
