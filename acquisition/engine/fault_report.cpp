#include "pinhole/acquisition/engine/fault_report.hpp"

namespace pinhole::acquisition {

nlohmann::json fault_json(const FaultRecord& f) {
  nlohmann::json slice = nullptr;
  if (f.grid_index >= 0) {
    slice = {{"grid_index", f.grid_index}, {"pass", f.pass}, {"pass_slice", f.pass_slice}, {"z_um", f.z_um}};
    if (!f.channel.empty()) slice["channel"] = f.channel;
  }
  return {{"kind", f.kind},   {"device", f.device},   {"message", f.message},
          {"slice", slice},   {"retries", f.retries}, {"recovered", f.recovered}};
}

nlohmann::json faults_json(const std::vector<FaultRecord>& faults) {
  nlohmann::json out = nlohmann::json::array();
  for (const FaultRecord& f : faults) out.push_back(fault_json(f));
  return out;
}

nlohmann::json fatal_fault_json(const std::vector<FaultRecord>& faults) {
  if (faults.empty() || faults.back().recovered) return nullptr;
  return fault_json(faults.back());
}

}  // namespace pinhole::acquisition
