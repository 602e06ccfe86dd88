#pragma once
// Fault injection for reliability work, from the `simulation.faults` list:
//   - {kind: dropped_frame, at_frame: N}        frame N never arrives (grab times out; its
//                                                sequence number is skipped)
//   - {kind: frame_timeout, at_frame: N, count: K}  the grab of frame N times out K times,
//                                                then the frame arrives late
//   - {kind: wrong_size_frame, at_frame: N}      frame N comes back with half its rows
//   - {kind: slow_detector, factor: F, at_frame: N}  from frame N on, frames take F times longer
//   - {kind: stage_stall, at_move: N}            move N is accepted but the stage never moves
//                                                nor settles
//   - {kind: stage_timeout, at_move: N}          move N fails with a TimeoutError
//   - {kind: position_error, at_move: N, error_um: E}  move N ends E µm off target
//   - {kind: disconnect, device: stage|detector|light_path, at_move|at_frame|at_configure: N}
//                                                that call and every later one fails
// Frames count from 0 in the order they are triggered; moves and configure calls
// count from 0 in the order they are made.

#include <string>
#include <vector>

#include "pinhole/drivers/config_node.hpp"

namespace pinhole::sim {

enum class FaultKind {
  DroppedFrame,
  FrameTimeout,
  WrongSizeFrame,
  SlowDetector,
  StageStall,
  StageTimeout,
  PositionError,
  Disconnect,
};

struct Fault {
  FaultKind kind;
  std::string device;  // stage, detector, light_path
  long long at = 0;
  long long count = 1;
  double error_um = 0.0;
  double factor = 1.0;
};

class FaultPlan {
 public:
  static FaultPlan from_config(const drivers::ConfigNode& list);

  // The fault of `kind` scheduled at exactly `index`, or nullptr.
  const Fault* at(FaultKind kind, long long index) const;
  // Frame-time factor for frame `index` (1 without a slow_detector fault).
  double slow_factor(long long frame_index) const;
  // Whether `device` is disconnected by call number `index`.
  bool disconnected(const std::string& device, long long index) const;
  bool empty() const { return faults_.empty(); }

 private:
  std::vector<Fault> faults_;
};

}  // namespace pinhole::sim
