#include "findings.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace pinhole::reproduce {

namespace {

// Above this share of the bead's voxels at 255 the auto iso's plateau is itself clipped
// (the measurer then reads the contrast from the rims).
constexpr double kMostlyClippedPct = 50.0;

const Reading& cell(const MeasuredReportTable& t, Configuration c, Vertices v) {
  return t.ours[static_cast<int>(c)][static_cast<int>(v)];
}

const MeasuredReportTable* table_number(const std::vector<MeasuredReportTable>& tables,
                                        int number) {
  for (const auto& t : tables)
    if (t.report->number == number) return &t;
  return nullptr;
}

}  // namespace

std::vector<Finding> check_findings(const std::vector<MeasuredReportTable>& tables,
                                    const ThresholdSweep& sweep, const DividingStudy& dividing,
                                    const std::vector<MethodRow>& default_rows) {
  std::vector<Finding> out;
  const std::array<Configuration, 2> configurations{Configuration::LargerVolume,
                                                    Configuration::SmallerVolume};

  {
    int more = 0, cells = 0;
    double least = INFINITY;
    for (const auto& t : tables) {
      for (Configuration c : configurations) {
        const double d =
            cell(t, c, Vertices::Midpoint).volume_um3 - cell(t, c, Vertices::Exact).volume_um3;
        more += d > 0, ++cells, least = std::min(least, d);
      }
    }
    out.push_back(
        {"Using the middle point of the edge always results in larger volume than the exact "
         "intersection point.",
         more == cells,
         fmt::format("midpoint above exact in {} of {} (table, configuration) pairs of Tables 1-5 "
                     "(the least by {:.2f} um3)",
                     more, cells, least)});
  }
  if (const auto* with = table_number(tables, 2), *without = table_number(tables, 3);
      with && without) {
    double least = INFINITY;
    for (Configuration c : configurations)
      for (Vertices v : {Vertices::Exact, Vertices::Midpoint})
        least =
            std::min(least, cell(*without, c, v).area_error_pct - cell(*with, c, v).area_error_pct);
    const Reading& a = cell(*with, Configuration::LargerVolume, Vertices::Exact);
    const Reading& b = cell(*without, Configuration::LargerVolume, Vertices::Exact);
    out.push_back(
        {"The median operator cuts the surface area error, the volume changing only slightly "
         "(Table 2 against Table 3).",
         least > 0,
         fmt::format(
             "exact, larger-volume: area {:+.2f} % with the median, {:+.2f} % without; volume "
             "{:+.2f} % and {:+.2f} %; the median lowers the area error by at least {:.2f} points "
             "in every cell",
             a.area_error_pct, b.area_error_pct, a.volume_error_pct, b.volume_error_pct, least)});
  }
  {
    std::string evidence;
    double widest = 0;
    for (const Series& s : sweep.volume_error) {
      if (s.points_only || s.y.empty()) continue;
      const auto [lo, hi] = std::minmax_element(s.y.begin(), s.y.end());
      widest = std::max(widest, *hi - *lo);
      evidence += fmt::format("{}{}: volume error {:+.2f} to {:+.2f} %",
                              evidence.empty() ? "" : "; ", s.label, *lo, *hi);
    }
    out.push_back(
        {"The threshold value is very critical: different thresholds give different accuracy.",
         widest > 2.0, evidence + fmt::format(" over the sweep's levels")});
  }
  {
    double spread = 0, least = INFINITY;
    for (const Series& s : dividing.area_error) {
      if (s.y.empty()) continue;
      least = std::min(least, *std::min_element(s.y.begin(), s.y.end()));
      spread = std::max(spread, std::abs(s.y.back() - s.y.front()));
    }
    double lo = INFINITY, hi = -INFINITY;
    for (const Series& s : dividing.area_error)
      if (!s.y.empty()) lo = std::min(lo, s.y.back()), hi = std::max(hi, s.y.back());
    out.push_back(
        {"The dividing cubes' surface area error does not shrink with the cube size, and depends "
         "on the orientation.",
         least > 20.0 && spread < 5.0 && hi - lo > 3.0,
         fmt::format(
             "area error at least {:+.1f} % at every cube size; from the largest to the smallest "
             "cube it changes by at most {:.2f} points; at the smallest cube {:+.1f} to {:+.1f} % "
             "across the orientations",
             least, spread, lo, hi)});
  }
  {
    // Every data set, those whose bead mostly clips at 255 included (there
    // the measurer reads the contrast from the rims below the clip).
    double worst_volume = 0, worst_area = 0;
    std::string clipped;
    for (const MethodRow& r : default_rows) {
      worst_volume = std::max(worst_volume, std::abs(r.reading.volume_error_pct));
      worst_area = std::max(worst_area, std::abs(r.reading.area_error_pct));
      const double share = r.clipped_pct.value_or(0.0);
      if (share > kMostlyClippedPct) {
        clipped += fmt::format(
            "{}{} ({:.0f} % of its voxels >= iso at 255: {:+.2f} % volume, {:+.2f} % area)",
            clipped.empty() ? "" : ", ", r.data->spec.name, share, r.reading.volume_error_pct,
            r.reading.area_error_pct);
      }
    }
    out.push_back(
        {"pinhole's default pipeline measures the same data within 0.5 % volume and 1 % area.",
         !default_rows.empty() && worst_volume <= 0.5 && worst_area <= 1.0,
         fmt::format("worst volume error {:.3f} %, worst area error {:.3f} % over {} data sets{}",
                     worst_volume, worst_area, default_rows.size(),
                     clipped.empty() ? "" : "; where most of the bead clips: " + clipped)});
  }
  return out;
}

}  // namespace pinhole::reproduce
