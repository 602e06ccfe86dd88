#pragma once
// The faults of a scan as they appear in its report: `scan.faults` lists every
// fault met (kind, device, slice, retries, recovered), `scan.fault` is the one
// that ended the scan (null when none did).

#include <vector>

#include <nlohmann/json.hpp>

#include "pinhole/acquisition/engine/engine.hpp"

namespace pinhole::acquisition {

nlohmann::json fault_json(const FaultRecord& fault);
nlohmann::json faults_json(const std::vector<FaultRecord>& faults);
// The aborting fault, or null.
nlohmann::json fatal_fault_json(const std::vector<FaultRecord>& faults);

}  // namespace pinhole::acquisition
