#pragma once
// The acquisition engine: executes a plan on an instrument, frame by frame.
//
// It drives devices only through the driver interfaces, stamps every frame with
// where and how it was taken, and publishes it to the FrameBus. Cancellation
// and pause take effect at slice boundaries.

#include <atomic>
#include <functional>
#include <optional>
#include <string>

#include "pinhole/acquisition/engine/frame_bus.hpp"
#include "pinhole/acquisition/engine/instrument.hpp"
#include "pinhole/acquisition/plan/scan_plan.hpp"

namespace pinhole::acquisition {

// Set from any thread; the engine looks at it between slices.
struct ScanControl {
  std::atomic<bool> cancel{false};
  std::atomic<bool> pause{false};
};

struct EngineOutcome {
  ScanState state = ScanState::Running;
  std::string reason;             // why it was cancelled or failed
  int frames_published = 0;
  int frames_planned = 0;
  int grab_retries = 0;
  double started_s = 0.0;         // instrument clock
  double finished_s = 0.0;
};

class Engine {
 public:
  Engine(Instrument& instrument, const ScanPlan& plan);

  // Runs the whole plan. Device errors end the scan as Failed (after retries)
  // with the frames so far published; the bus is not closed here.
  EngineOutcome run(FrameBus& bus, ScanControl& control);

  static int frames_planned(const ScanPlan& plan);

 private:
  void move_and_settle(double z_um);
  void wait_for_move(double z_um);
  void apply_channel(const ChannelPlan& channel);
  drivers::Frame grab_one(EngineOutcome& outcome);  // with the timeout retry policy
  FramePtr acquire(const ChannelPlan& channel, int channel_index, int pass, int pass_slice,
                   int grid_index, double z_commanded_um, double z_readback_um,
                   EngineOutcome& outcome);

  Instrument& instrument_;
  const ScanPlan& plan_;
  int active_channel_ = -1;
  std::optional<double> last_target_um_;  // for backlash: which way the last move went
  bool detector_running_ = false;
  double scan_start_s_ = 0.0;
};

}  // namespace pinhole::acquisition
