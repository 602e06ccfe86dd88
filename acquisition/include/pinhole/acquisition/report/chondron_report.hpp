#pragma once
// The quantities a chondron study wants, derived from a two-channel scan: the
// chondrocyte volume (the cell channel's object), the total chondron volume
// (what the capsule channel's object encloses, the cell filled in) and the
// pericellular volume (their difference), as the simulator defines them in its
// truth records "cell", "chondron" and "capsule".

#include <array>
#include <vector>

#include <nlohmann/json.hpp>

#include "pinhole/acquisition/plan/scan_plan.hpp"
#include "pinhole/acquisition/report/report.hpp"
#include "pinhole/drivers/instrument_knowledge.hpp"

namespace pinhole::acquisition {

// Each capsule object paired with the cell object inside it (one to one), its
// volumes, and with truth the matched chondron's and the errors in %. Objects
// of either channel left without a partner are listed with the reason.
// `origin_um`: the stack's pixel (0, 0) in the truth's frame (StackDescription::origin_um).
nlohmann::json chondron_report(const ChondronChannels& roles, const std::vector<ChannelMeasurement>& channels,
                               const std::vector<drivers::GroundTruth>& truth, const std::array<double, 3>& origin_um);

}  // namespace pinhole::acquisition
