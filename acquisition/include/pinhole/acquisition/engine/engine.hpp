#pragma once
// The acquisition engine: executes a plan on an instrument, frame by frame.
//
// It drives devices only through the driver interfaces, stamps every frame with
// where and how it was taken, and publishes it to the FrameBus. Cancellation
// and pause take effect at slice boundaries.
//
// Fault policy (docs/reliability.md has the whole matrix): a frame timeout or
// lost frame re-arms the detector (stop, start) and re-triggers; a wrong-size
// frame is discarded and retaken; a stage that does not acknowledge, stalls or
// settles outside tolerance is stopped and sent again. Each is tried
// kAttempts times in all, every retry logged and recorded in
// EngineOutcome::faults; then the scan aborts with the frames so far. A device
// error that is not a timeout (e.g. a disconnected device) and a failed sink
// abort at once: repeating commands to a device in an unknown state is unsafe,
// and a sink that failed cannot take the retaken frame either.

#include <atomic>
#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "pinhole/acquisition/engine/frame_bus.hpp"
#include "pinhole/acquisition/engine/instrument.hpp"
#include "pinhole/acquisition/plan/scan_plan.hpp"

namespace pinhole::acquisition {

// Set from any thread; the engine looks at it between slices.
struct ScanControl {
  std::atomic<bool> cancel{false};
  std::atomic<bool> pause{false};
};

// One fault met during a scan: what, where (the slice being taken), how often
// it was retried and whether the scan went on.
struct FaultRecord {
  std::string kind;     // frame_timeout, wrong_size_frame, stage_timeout, stage_stall,
                        // position_error, device_error, sink_failed, disk_full
  std::string device;   // device or sink name
  std::string message;  // the last error seen
  int grid_index = -1;  // the slice (grid position) being taken; -1 before the first
  int pass = 0;
  int pass_slice = 0;
  std::string channel;  // "" while moving
  double z_um = 0.0;    // commanded z of that slice
  int retries = 0;
  bool recovered = false;  // the retry worked and the scan went on
};

struct EngineOutcome {
  ScanState state = ScanState::Running;
  std::string reason;             // why it was cancelled or failed
  int frames_published = 0;
  int frames_planned = 0;
  int grab_retries = 0;
  std::vector<FaultRecord> faults;  // in the order met; the aborting one (if any) last
  std::optional<double> focus_um;  // a relative grid's anchor: the stage read-back at scan start
  double started_s = 0.0;         // instrument clock
  double finished_s = 0.0;
  // Wall time each channel's last frame came from the detector (its index), and
  // the scan's last frame; unset until one came.
  std::vector<std::optional<std::chrono::steady_clock::time_point>> last_frame_at;
  std::optional<std::chrono::steady_clock::time_point> scan_last_frame_at;
};

class Engine {
 public:
  Engine(Instrument& instrument, const ScanPlan& plan);

  // Runs the whole plan. Device errors end the scan as Failed (after retries)
  // with the frames so far published; the bus is not closed here.
  EngineOutcome run(FrameBus& bus, ScanControl& control);

  static int frames_planned(const ScanPlan& plan);
  static constexpr int kAttempts = 3;  // tries per frame or move before the scan aborts

 private:
  struct Where {
    int grid_index = -1, pass = 0, pass_slice = 0;
    std::string channel;
    double z_um = 0.0;
  };
  FaultRecord fault(std::string kind, std::string device, std::string message, int retries, bool recovered) const;
  void move_and_settle(double z_um, EngineOutcome& outcome);  // with the move retry policy
  void move_once(double z_um);
  void wait_for_move(double z_um);
  void apply_channel(const ChannelPlan& channel);
  void rearm_detector();
  drivers::Frame grab_one(EngineOutcome& outcome);  // with the timeout retry policy
  drivers::Frame grab_checked(const ChannelPlan& channel, EngineOutcome& outcome);  // + wrong-size policy
  FramePtr acquire(const ChannelPlan& channel, int channel_index, int pass, int pass_slice,
                   int grid_index, double z_commanded_um, double z_readback_um,
                   EngineOutcome& outcome);

  Instrument& instrument_;
  const ScanPlan& plan_;
  int active_channel_ = -1;
  std::optional<double> last_target_um_;  // for backlash: which way the last move went
  bool detector_running_ = false;
  double scan_start_s_ = 0.0;
  Where where_;
};

}  // namespace pinhole::acquisition
