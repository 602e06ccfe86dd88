#include "pinhole/acquisition/report/chondron_report.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "pinhole/acquisition/report/truth_matching.hpp"

namespace pinhole::acquisition {

using nlohmann::json;

namespace {

const ChannelMeasurement* find_channel(const std::vector<ChannelMeasurement>& channels, const std::string& name) {
  const auto it = std::find_if(channels.begin(), channels.end(), [&](const auto& c) { return c.channel == name; });
  return it == channels.end() ? nullptr : &*it;
}

bool inside(const std::array<double, 3>& p, const processing::ObjectMeasurement& o) {
  for (int i = 0; i < 3; ++i) {
    if (p[i] < o.bbox_min_um[i] || p[i] > o.bbox_max_um[i]) return false;
  }
  return true;
}

struct ChondronTruth {
  std::string object;
  double cell = 0, total = 0, pericellular = 0;
};

// The truth of the specimen object a measured object was matched to, when that object is a chondron.
std::optional<ChondronTruth> chondron_truth(const TruthMatch* match, const std::vector<drivers::GroundTruth>& truth) {
  if (!match || !match->truth) return std::nullopt;
  ChondronTruth t{match->truth->record.object};
  bool cell = false, total = false, capsule = false;
  for (const auto& r : truth) {
    if (r.object != t.object) continue;
    if (r.compartment == "cell") t.cell = r.volume_um3, cell = true;
    if (r.compartment == "chondron" && r.dye.empty()) t.total = r.volume_um3, total = true;
    if (r.compartment == "capsule") t.pericellular = r.volume_um3, capsule = true;
  }
  if (!(cell && total && capsule)) return std::nullopt;
  return t;
}

}  // namespace

json chondron_report(const ChondronChannels& roles, const std::vector<ChannelMeasurement>& channels,
                     const std::vector<drivers::GroundTruth>& truth, const std::array<double, 3>& origin_um) {
  json out = {{"cell_channel", roles.cell}, {"capsule_channel", roles.capsule}};
  json chondrons = json::array();
  json unpaired = json::array();
  const ChannelMeasurement* cell_ch = find_channel(channels, roles.cell);
  const ChannelMeasurement* capsule_ch = find_channel(channels, roles.capsule);
  if (!cell_ch || !capsule_ch) {
    out["chondrons"] = chondrons;
    out["unpaired"] = unpaired;
    return out;
  }
  const auto& cells = cell_ch->result.objects;
  const auto& capsules = capsule_ch->result.objects;

  // A cell belongs to the capsule around it: its centre inside the capsule's box and
  // smaller than what the capsule encloses. Nearest centres pair first, each object once.
  struct Pair {
    double distance;
    std::size_t capsule, cell;
  };
  std::vector<Pair> pairs;
  for (std::size_t p = 0; p < capsules.size(); ++p) {
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (!inside(cells[c].centroid_um, capsules[p])) continue;
      if (cells[c].volume_um3 >= capsules[p].enclosed_volume_um3) continue;
      double d2 = 0;
      for (int i = 0; i < 3; ++i) d2 += std::pow(cells[c].centroid_um[i] - capsules[p].centroid_um[i], 2);
      pairs.push_back({std::sqrt(d2), p, c});
    }
  }
  std::stable_sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.distance < b.distance; });
  std::vector<int> cell_of(capsules.size(), -1);
  std::vector<bool> cell_used(cells.size(), false);
  for (const Pair& p : pairs) {
    if (cell_of[p.capsule] >= 0 || cell_used[p.cell]) continue;
    cell_of[p.capsule] = static_cast<int>(p.cell);
    cell_used[p.cell] = true;
  }

  const std::vector<TruthShape> shapes = truth_shapes(in_stack_frame(truth, origin_um));
  const std::vector<TruthMatch> capsule_matches = match_channel(capsule_ch->dye, capsules, shapes);
  const std::vector<TruthMatch> cell_matches = match_channel(cell_ch->dye, cells, shapes);
  for (std::size_t p = 0; p < capsules.size(); ++p) {
    if (cell_of[p] < 0) {
      unpaired.push_back({{"channel", roles.capsule}, {"object_id", capsules[p].id},
                          {"reason", "no cell object of channel " + roles.cell + " lies inside it"}});
      continue;
    }
    const auto& cell = cells[cell_of[p]];
    const double total = capsules[p].enclosed_volume_um3;
    json c = {{"cell_object", cell.id},
              {"capsule_object", capsules[p].id},
              {"cell_volume_um3", cell.volume_um3},
              {"total_volume_um3", total},
              {"pericellular_volume_um3", total - cell.volume_um3}};
    std::optional<ChondronTruth> t = chondron_truth(&capsule_matches[p], truth);
    if (!t) t = chondron_truth(&cell_matches[cell_of[p]], truth);
    if (t) {
      c["truth"] = {{"object", t->object},
                    {"cell_volume_um3", t->cell},
                    {"total_volume_um3", t->total},
                    {"pericellular_volume_um3", t->pericellular}};
      c["error_pct"] = {{"cell", error_pct(cell.volume_um3, t->cell)},
                        {"total", error_pct(total, t->total)},
                        {"pericellular", error_pct(total - cell.volume_um3, t->pericellular)}};
    }
    chondrons.push_back(c);
  }
  for (std::size_t c = 0; c < cells.size(); ++c) {
    if (!cell_used[c]) {
      unpaired.push_back({{"channel", roles.cell}, {"object_id", cells[c].id},
                          {"reason", "no capsule object of channel " + roles.capsule + " encloses it"}});
    }
  }
  out["chondrons"] = chondrons;
  out["unpaired"] = unpaired;
  return out;
}

}  // namespace pinhole::acquisition
