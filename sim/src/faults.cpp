#include "pinhole/sim/faults.hpp"

#include <fmt/format.h>

namespace pinhole::sim {

using drivers::ConfigNode;

FaultPlan FaultPlan::from_config(const ConfigNode& list) {
  FaultPlan plan;
  for (const ConfigNode& node : list.elements()) {
    const std::string kind = node.choice("kind", {"dropped_frame", "frame_timeout", "wrong_size_frame",
                                                  "slow_detector", "stage_stall", "stage_timeout",
                                                  "position_error", "disconnect"});
    Fault f{};
    auto index = [&](const char* key) {
      const long long v = node.integer(key);
      if (v < 0) node.child(key).fail(fmt::format("must be >= 0 (got {})", v));
      return v;
    };
    if (kind == "dropped_frame" || kind == "wrong_size_frame") {
      node.allow_only({"kind", "at_frame"});
      f.kind = kind == "dropped_frame" ? FaultKind::DroppedFrame : FaultKind::WrongSizeFrame;
      f.device = "detector";
      f.at = index("at_frame");
    } else if (kind == "frame_timeout") {
      node.allow_only({"kind", "at_frame", "count"});
      f.kind = FaultKind::FrameTimeout;
      f.device = "detector";
      f.at = index("at_frame");
      f.count = node.integer_or("count", 1);
      if (f.count < 1) node.child("count").fail("must be >= 1");
    } else if (kind == "slow_detector") {
      node.allow_only({"kind", "factor", "at_frame"});
      f.kind = FaultKind::SlowDetector;
      f.device = "detector";
      f.at = node.has("at_frame") ? index("at_frame") : 0;
      f.factor = node.number_in("factor", 1.0, 1e6);
    } else if (kind == "stage_stall" || kind == "stage_timeout") {
      node.allow_only({"kind", "at_move"});
      f.kind = kind == "stage_stall" ? FaultKind::StageStall : FaultKind::StageTimeout;
      f.device = "stage";
      f.at = index("at_move");
    } else if (kind == "position_error") {
      node.allow_only({"kind", "at_move", "error_um"});
      f.kind = FaultKind::PositionError;
      f.device = "stage";
      f.at = index("at_move");
      f.error_um = node.number_in("error_um", -1000.0, 1000.0);
    } else {
      node.allow_only({"kind", "device", "at_move", "at_frame", "at_configure"});
      f.kind = FaultKind::Disconnect;
      f.device = node.choice("device", {"stage", "detector", "light_path"});
      const char* key = f.device == "stage" ? "at_move" : f.device == "detector" ? "at_frame" : "at_configure";
      for (const char* other : {"at_move", "at_frame", "at_configure"}) {
        if (std::string(other) != key && node.has(other)) {
          node.child(other).fail(fmt::format("does not apply to device {} (use {})", f.device, key));
        }
      }
      f.at = index(key);
    }
    plan.faults_.push_back(f);
  }
  return plan;
}

const Fault* FaultPlan::at(FaultKind kind, long long index) const {
  for (const Fault& f : faults_) {
    if (f.kind == kind && f.at == index) return &f;
  }
  return nullptr;
}

double FaultPlan::slow_factor(long long frame_index) const {
  double factor = 1.0;
  for (const Fault& f : faults_) {
    if (f.kind == FaultKind::SlowDetector && frame_index >= f.at) factor *= f.factor;
  }
  return factor;
}

bool FaultPlan::disconnected(const std::string& device, long long index) const {
  for (const Fault& f : faults_) {
    if (f.kind == FaultKind::Disconnect && f.device == device && index >= f.at) return true;
  }
  return false;
}

}  // namespace pinhole::sim
