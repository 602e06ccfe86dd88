#pragma once
// The 1998 report's measurements of its 15 um bead (Fong, Klette, Poole,
// Wong, CITR-TR-31, section 5.3, Tables 1-5), as printed, to set beside
// pinhole's on simulated data of the same kind.

#include <array>

namespace pinhole::reproduce {

// The report's truth for the bead (section 5.3: diameter 15 um).
inline constexpr double kReportBeadVolumeUm3 = 1767.15;
inline constexpr double kReportBeadAreaUm2 = 706.86;

// One cell of a table: a volume and an area with their errors in %.
struct ReportCell {
  double volume_um3 = 0;
  double volume_error_pct = 0;
  double area_um2 = 0;
  double area_error_pct = 0;
};

// The report's ambiguity configurations (rows) and vertex placements (columns).
enum class Configuration { LargerVolume = 0, SmallerVolume = 1 };
enum class Vertices { Exact = 0, Midpoint = 1 };

struct ReportTable {
  int number = 0;        // 1..5
  bool bright = true;    // Tables 1-3: the data set taken at the higher voltage
  double threshold = 0;  // grey level, a voxel >= it is in
  bool median = true;    // the 3x3 median on every slice first (Table 3: without)
  // cells[configuration][vertices]
  std::array<std::array<ReportCell, 2>, 2> cells{};
  const ReportCell& cell(Configuration c, Vertices v) const {
    return cells[static_cast<int>(c)][static_cast<int>(v)];
  }
};

// Tables 1 to 5 in the report's order.
const std::array<ReportTable, 5>& report_tables();

}  // namespace pinhole::reproduce
